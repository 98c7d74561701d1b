"""Package faces whose names are imported on first use (PEP 562).

``bikemodels COMMAND --help`` imports each command's module, e.g.
``bikemodels.whipple.cli``, and with it that module's package. Were the
package's ``__init__`` to import its models up front, every start of the
command would load scipy, pandas and the compiled extensions first.
"""
from __future__ import annotations

import importlib
import sys


def lazy_names(package: str, sources: dict[str, list[str]]):
    """``__getattr__`` and ``__dir__`` for ``package``: each name of
    ``sources`` (submodule, e.g. ".model" -> the names it gives) is imported
    from its submodule when first used, and any other submodule on access
    (as the imports of an eager face made them attributes)."""
    origin = {name: module for module, names in sources.items() for name in names}

    def __getattr__(name):
        if name in origin:
            value = getattr(importlib.import_module(origin[name], package), name)
        elif name.startswith("__"):
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        else:
            try:
                value = importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as exc:
                if exc.name != f"{package}.{name}":
                    raise
                raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        setattr(sys.modules[package], name, value)  # found directly from now on
        return value

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(origin))

    return __getattr__, __dir__
