"""bikemodels._lazy: the package faces import their names on first use, and
every name they promise (``__all__``) resolves to the object its submodule
defines; an unknown name is an AttributeError, as for an eager module."""
import importlib
import subprocess
import sys

import pytest

FACES = ["bikemodels.whipple", "bikemodels.braking", "bikemodels.tyre"]


@pytest.mark.parametrize("face", FACES)
def test_every_promised_name_resolves_to_its_submodules_object(face):
    package = importlib.import_module(face)
    for name in package.__all__:
        value = getattr(package, name)
        home = getattr(value, "__module__", None)
        if home is not None and home.startswith(face + "."):  # classes, functions
            assert getattr(importlib.import_module(home), name) is value, (face, name)
    assert set(package.__all__) <= set(dir(package))


@pytest.mark.parametrize("face", FACES)
def test_unknown_names_are_attribute_errors(face):
    package = importlib.import_module(face)
    with pytest.raises(AttributeError, match="no_such_name"):
        package.no_such_name


@pytest.mark.parametrize("face", FACES)
def test_star_import_gives_every_name(face):
    code = (f"ns = {{}}; exec('from {face} import *', ns); "
            f"import {face} as p; print(sorted(set(p.__all__) - set(ns)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


def test_whipple_recovery_stays_the_function_once_its_module_is_imported():
    """The map's module is recovery_map: a submodule named recovery would
    replace the function on the package when imported."""
    import bikemodels.whipple as face
    from bikemodels.whipple import recovery_map

    assert face.recovery is recovery_map.recovery and callable(face.recovery)
