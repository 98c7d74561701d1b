"""The generated CasADi functions of a model (needs the optional casadi package).

They are the same straight-line programs as the generated C, as casadi
SX graphs: use them for exact derivatives and optimisation, e.g.

    >>> f = casadi_functions("whipple_toroidal")["eom"]
    >>> f(q, u, r, p)          # same flat output as the C function
"""
from __future__ import annotations

import importlib
import importlib.util
from pathlib import Path

from .errors import BikemodelsError


def _module(model: str):
    name = f"bikemodels._generated.{model}_casadi"
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError:
        pass
    # Running from a source checkout: generated/ sits beside the package.
    path = Path(__file__).resolve().parents[1] / "generated" / f"{model}_casadi.py"
    if not path.exists():
        raise BikemodelsError(f"no generated CasADi functions for model {model!r}")
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def casadi_functions(model: str = "whipple_toroidal", names=None) -> dict:
    """{name: casadi.Function} for the model's generated programs."""
    try:
        import casadi  # noqa: F401
    except ImportError as exc:
        raise BikemodelsError("the CasADi functions need casadi: pip install 'bikemodels[casadi]'") from exc
    return _module(model).functions(names)
