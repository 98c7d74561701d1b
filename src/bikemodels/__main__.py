"""``python -m bikemodels`` is the ``bikemodels`` command."""
import importlib
import importlib.util
import os
import sys


def _compiled_main():
    """``bikemodels.cli.main`` of a package whose extensions are compiled.

    In a source checkout ``python -m bikemodels`` finds the uncompiled tree
    first (the current directory leads ``sys.path``); then the installed
    package is used instead, or a one-line error says what to do.
    """
    if importlib.util.find_spec("bikemodels._native.eigen") is not None:
        from .cli import main
        return main
    tree = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != tree]
    for name in [m for m in sys.modules if m == "bikemodels" or m.startswith("bikemodels.")]:
        del sys.modules[name]
    try:
        if importlib.util.find_spec("bikemodels._native.eigen") is None:
            raise ImportError
        return importlib.import_module("bikemodels.cli").main
    except ImportError:
        sys.stderr.write("bikemodels: error: the compiled extensions are missing (this is "
                         "the uncompiled source tree); install first: pip install . "
                         "(or make test)\n")
        raise SystemExit(2) from None


raise SystemExit(_compiled_main()())
