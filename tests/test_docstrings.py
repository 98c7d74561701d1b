"""Every public function, class and method of the modules below has a
numpydoc docstring; one that takes arguments says what it takes or returns
in a ``Parameters`` or ``Returns`` section (what the API reference renders
through napoleon). The modules' docstrings were written to this rule; the
others (whipple.sweep, .stability, braking.sensors, .plant, .calibration,
.measurement, tyre.tir, .magic_formula, fmu) are still to follow it."""
import importlib
import inspect
import re

import pytest

MODULES = [
    "bikemodels.whipple.model", "bikemodels.whipple.parameters", "bikemodels.whipple.readers",
    "bikemodels.whipple.design_space", "bikemodels.whipple.hurwitz",
    "bikemodels.whipple.optimize", "bikemodels.whipple.plotting",
    "bikemodels.tyre.burckhardt", "bikemodels.tyre.bicycle", "bikemodels.tyre.transient",
    "bikemodels.tyre.vertical", "bikemodels.tyre.fit", "bikemodels.tyre.native",
    "bikemodels.linearize", "bikemodels.casadi_functions", "bikemodels.files",
    "bikemodels.errors", "bikemodels.figures",
    "bikemodels.braking.road", "bikemodels.braking.riders", "bikemodels.braking.inputs",
    "bikemodels.braking.limits", "bikemodels.braking.manoeuvre", "bikemodels.braking.signals",
    "bikemodels.braking.parameters", "bikemodels.braking.model",
    "bikemodels.braking.calibration", "bikemodels.braking.measurement",
]
SECTION = re.compile(r"^(Parameters|Returns)\n-{3,}$", re.MULTILINE)


def _public(module):
    """(qualified name, object) of every public function, class and method defined there."""
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj):
            yield name, obj
        elif inspect.isclass(obj):
            yield name, obj
            for attr, member in vars(obj).items():
                if attr.startswith("_"):
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                if inspect.isfunction(member) or isinstance(member, property):
                    yield f"{name}.{attr}", member


def _takes_arguments(function):
    parameters = inspect.signature(function).parameters
    return any(p not in ("self", "cls") for p in parameters)


@pytest.mark.parametrize("module_name", MODULES)
def test_every_public_name_says_what_it_takes_and_returns(module_name):
    module = importlib.import_module(module_name)
    names = list(_public(module))
    assert names, f"{module_name} has no public functions or classes"
    undocumented, no_sections = [], []
    for name, obj in names:
        doc = inspect.getdoc(obj.fget if isinstance(obj, property) else obj)
        if not doc or not doc.strip():
            undocumented.append(name)
        elif inspect.isfunction(obj) and _takes_arguments(obj) and not SECTION.search(doc):
            no_sections.append(name)
    assert not undocumented, f"{module_name}: no docstring: {undocumented}"
    assert not no_sections, f"{module_name}: no Parameters or Returns section: {no_sections}"
