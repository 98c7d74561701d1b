"""Compiled extensions (built by ``pip install .`` from generated/ and the C here).

The src layout keeps this uncompiled tree off ``sys.path`` for Python started
in the checkout; put there by hand (``PYTHONPATH=src``) its extensions are
missing, and a bare "cannot import name" would not say why.
"""
import importlib
import os


def __getattr__(name):
    if name.startswith("__"):
        raise AttributeError(name)
    try:
        return importlib.import_module(f"{__name__}.{name}")
    except ModuleNotFoundError as exc:
        here = os.path.dirname(os.path.abspath(__file__))
        compiled = any(f.endswith((".so", ".pyd")) for f in os.listdir(here))
        if exc.name != f"{__name__}.{name}" or compiled:
            raise
        tree = os.path.dirname(os.path.dirname(here))
        raise ImportError(
            f"bikemodels._native.{name} is not compiled in {tree}: Python imported the "
            "uncompiled source tree (is it on PYTHONPATH or sys.path?). Install with "
            "`pip install .` (or `make install`) and import the installed package.") from None
