"""Every public function, class and method of the package has a numpydoc
docstring; one that takes arguments says what it takes or returns in a
``Parameters`` or ``Returns`` section (what the API reference renders
through napoleon).

The modules checked are found by walking the package, so a new module is
held to the rule without being listed here. Private modules (a dotted part
starting with ``_``: ``_native``, ``_generated``, ``tyre._checks``) are
skipped, and so is a module that defines no public function or class (only
constants, e.g. ``whipple.stability_limits``): it has nothing to check."""
import importlib
import inspect
import pkgutil
import re
import types

import pytest

import bikemodels

# Modules whose docstrings are being written; remove each when done.
NOT_YET: set = set()
SECTION = re.compile(r"^(Parameters|Returns)\n-{3,}$", re.MULTILINE)


def _public_module_names():
    """Dotted names of every module of the package with no private part."""
    for info in pkgutil.walk_packages(bikemodels.__path__, "bikemodels."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            yield info.name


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


def _missing(module):
    """(names with no docstring, functions taking arguments with no
    Parameters or Returns section) of ``module``."""
    undocumented, no_sections = [], []
    for name, obj in _public(module):
        doc = inspect.getdoc(obj.fget if isinstance(obj, property) else obj)
        if not doc or not doc.strip():
            undocumented.append(name)
        elif inspect.isfunction(obj) and _takes_arguments(obj) and not SECTION.search(doc):
            no_sections.append(name)
    return undocumented, no_sections


MODULES = [name for name in _public_module_names()
           if name not in NOT_YET and any(_public(importlib.import_module(name)))]


@pytest.mark.parametrize("module_name", MODULES)
def test_every_public_name_says_what_it_takes_and_returns(module_name):
    undocumented, no_sections = _missing(importlib.import_module(module_name))
    assert not undocumented, f"{module_name}: no docstring: {undocumented}"
    assert not no_sections, f"{module_name}: no Parameters or Returns section: {no_sections}"


def test_the_walk_finds_the_modules_of_every_subpackage():
    names = set(_public_module_names())
    for expected in ("bikemodels.cli", "bikemodels.whipple.stability",
                     "bikemodels.braking.road", "bikemodels.tyre.tir", "bikemodels.fmu.export"):
        assert expected in MODULES
    assert "bikemodels.whipple.stability_limits" in names  # constants only: walked, not checked
    assert "bikemodels.whipple.stability_limits" not in MODULES
    assert not any(name.split(".")[1].startswith("_") for name in names)


def test_every_exclusion_is_a_module_still_to_check():
    # an exclusion left behind after its module is renamed or removed would hide nothing
    names = set(_public_module_names())
    for name in NOT_YET:
        assert name in names
        assert any(_public(importlib.import_module(name)))


def test_the_check_flags_a_public_function_without_sections():
    module = types.ModuleType("synthetic")
    exec('''
def bare(x):
    """Twice x."""

def undocumented(x):
    pass

def sectioned(x):
    """Twice x.

    Parameters
    ----------
    x : float
        A length [m].
    """

def returns_only():
    """Two.

    Returns
    -------
    float
    """

def no_arguments():
    """Two."""

def _private(x):
    pass

class Box:
    """A box."""

    def size(self, scale):
        """The size times scale."""

    @property
    def volume(self):
        pass
''', module.__dict__)
    undocumented, no_sections = _missing(module)
    assert undocumented == ["undocumented", "Box.volume"]
    assert no_sections == ["bare", "Box.size"]
