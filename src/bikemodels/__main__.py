"""``python -m bikemodels`` is the ``bikemodels`` command."""
from .cli import main

raise SystemExit(main())
