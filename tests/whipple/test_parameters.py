"""Tests of bikemodels.whipple.parameters: the parameter table, values and validation rules."""
import ast
import dataclasses
import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

from bikemodels.errors import InertiaWarning
from bikemodels.whipple.parameters import (
    PARAMETER_MEANINGS,
    PARAMETER_NAMES,
    PARAMETER_UNITS,
    WhippleParameters,
)
from tests.paths import ROOT
from tests.whipple.parameter_checks import ORDER, TABLE_1, raises_parameter


@pytest.fixture
def bench():
    return WhippleParameters.benchmark()



# -- names, order, benchmark ------------------------------------------------
def test_names_order_units_meanings():
    assert PARAMETER_NAMES == tuple(ORDER)
    assert list(PARAMETER_UNITS) == ORDER and list(PARAMETER_MEANINGS) == ORDER
    assert [f.name for f in dataclasses.fields(WhippleParameters)] == ORDER
    assert PARAMETER_UNITS["lam"] == "rad" and PARAMETER_UNITS["IBxz"] == "kg m^2"
    assert all(PARAMETER_MEANINGS[n] for n in ORDER)


def test_order_matches_codegen_table():
    # Parsed, not imported: the runtime must not need sympy.
    tree = ast.parse((ROOT / "codegen" / "whipple_toroidal.py").read_text())
    table = next(ast.literal_eval(node.value) for node in tree.body
                 if isinstance(node, ast.Assign)
                 and getattr(node.targets[0], "id", None) == "PARAMETERS")
    assert tuple(name for name, _, _ in table) == PARAMETER_NAMES
    assert {name: unit for name, unit, _ in table} == PARAMETER_UNITS


def test_benchmark_is_table_1(bench):
    assert bench.to_dict() == {**TABLE_1, "rcR": 0.0, "rcF": 0.0}
    assert bench.lam == math.pi / 10  # exactly


def test_docstring_names_every_parameter():
    doc = WhippleParameters.__doc__
    for name in PARAMETER_NAMES:
        assert name in doc


def test_to_array(bench):
    arr = bench.to_array()
    assert arr.dtype == np.float64 and arr.shape == (28,)
    assert arr.tolist() == [bench.to_dict()[n] for n in ORDER]
    arr[0] = 99.0  # a copy: the set is unchanged
    assert bench.w == 1.02


def test_to_dict_from_dict_round_trip(bench):
    d = bench.to_dict()
    assert list(d) == ORDER
    assert WhippleParameters.from_dict(d) == bench
    crowned = bench.with_crowns(0.02, 0.5)
    assert WhippleParameters.from_dict(crowned.to_dict()) == crowned
    assert np.array_equal(WhippleParameters.from_dict(d).to_array(), bench.to_array())


def test_from_dict_defaults_crowns_only():
    assert WhippleParameters.from_dict(TABLE_1).rcR == 0.0
    without_g = {k: v for k, v in TABLE_1.items() if k != "g"}
    with raises_parameter("g", "missing", "my.json"):
        WhippleParameters.from_dict(without_g, source="my.json")


def test_from_dict_unknown_key():
    with raises_parameter("v", "unknown"):
        WhippleParameters.from_dict({**TABLE_1, "v": 5.0})


def test_from_dict_invalid_value_names_source():
    with raises_parameter("mB", "> 0", "(in my.json)"):
        WhippleParameters.from_dict({**TABLE_1, "mB": -1.0}, source="my.json")


def test_immutable(bench):
    with pytest.raises(dataclasses.FrozenInstanceError):
        bench.w = 2.0


def test_replace_and_with_crowns(bench):
    longer = bench.replace(w=1.1, mB=90)
    assert (longer.w, longer.mB, bench.w) == (1.1, 90.0, 1.02)
    assert isinstance(longer.mB, float)
    crowned = bench.with_crowns(rear=0.03)
    assert (crowned.rcR, crowned.rcF) == (0.03, 0.0)
    assert bench.with_crowns(front=0.04).with_crowns().rcF == 0.04
    with raises_parameter("mB", "> 0"):
        bench.replace(mB=0.0)
    with raises_parameter("rcF"):
        bench.with_crowns(front=-0.1)
    with raises_parameter("wheelbase", "unknown"):
        bench.replace(wheelbase=1.0)


def test_numpy_and_int_values_accepted():
    p = WhippleParameters(**{**TABLE_1, "mB": np.float32(85.0), "mR": np.int64(2)})
    assert type(p.mB) is float and p.mR == 2.0


# -- validation rules ---------------------------------------------------------
@pytest.mark.parametrize("name", ORDER)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_rejected(bench, name, bad):
    with raises_parameter(name, "finite"):
        bench.replace(**{name: bad})


@pytest.mark.parametrize("name", ["w", "c", "IBxz", "rcF"])
@pytest.mark.parametrize("bad", ["1.0", None, True, np.bool_(False), [1.0], 1j])
def test_non_numeric_rejected(bench, name, bad):
    with raises_parameter(name, "real number"):
        bench.replace(**{name: bad})


@pytest.mark.parametrize("name", ["w", "g", "rR", "mR", "mB", "mH", "rF", "mF"])
@pytest.mark.parametrize("bad", [0.0, -1e-12, -1.0])
def test_non_positive_rejected(bench, name, bad):
    with raises_parameter(name, "> 0"):
        bench.replace(**{name: bad})


@pytest.mark.parametrize("bad", [math.pi / 2, -math.pi / 2, 2.0, -3.0])
def test_lam_range(bench, bad):
    with raises_parameter("lam", "(-pi/2, pi/2)"):
        bench.replace(lam=bad)


def test_lam_negative_and_trail_negative_allowed(bench):
    assert bench.replace(lam=-1.5, c=-0.05).lam == -1.5


@pytest.mark.parametrize("crown, radius", [("rcR", 0.3), ("rcF", 0.35)])
def test_crown_rule(bench, crown, radius):
    # knife edge, ball, barrel-shaped roller and the bound are all allowed
    for ok in (0.0, 0.5 * radius, radius, 3 * radius, 100 * radius):
        assert getattr(bench.replace(**{crown: ok}), crown) == ok
    wheel = "rR" if crown == "rcR" else "rF"
    for bad in (-1e-9, -0.1, 100 * radius * (1 + 1e-9), 1e6):
        with raises_parameter(crown, f"[0, 100*{wheel}]"):
            bench.replace(**{crown: bad})


def test_crown_bound_follows_wheel_radius(bench):
    assert bench.replace(rR=1.0, rcR=50.0).rcR == 50.0
    with raises_parameter("rcR"):
        bench.replace(rR=0.1, rcR=50.0)


WHEEL_CASES = [
    # changes, offending parameter
    ({"IRxx": 0.0}, "IRxx"),
    ({"IRxx": -0.0603}, "IRxx"),
    ({"IRyy": 0.0}, "IRyy"),
    ({"IFxx": -1.0}, "IFxx"),
    ({"IFyy": -0.28}, "IFyy"),
]
FRAME_CASES = [
    ({"IBxz": 6.0}, "IBxz"),              # IBxx IBzz < IBxz^2: not definite
    ({"IBxz": -5.1}, "IBxz"),
    ({"IBzz": -2.8}, "IBzz"),
    ({"IBxx": 0.0}, "IBxx"),
    ({"IByy": -11.0}, "IByy"),
    ({"IHxz": 0.0205}, "IHxz"),           # IHxx IHzz < IHxz^2
]
# Positive definite, but the principal moments break I1 + I2 >= I3.
TRIANGLE_CASES = [
    ({"IRyy": 0.1207}, "IRyy", "rear wheel"),      # > 2 IRxx
    ({"IFyy": 0.2811}, "IFyy", "front wheel"),     # > 2 IFxx
    ({"IRxx": 0.05, "IRyy": 0.12}, "IRyy", "rear wheel"),
    ({"IByy": 12.5}, "IByy", "rear frame"),        # > IBxx + IBzz = 12
    ({"IByy": 1.0}, "IBxx", "rear frame"),         # in-plane moments 10 and 2 differ by > 1
    ({"IBxx": 1.0, "IByy": 1.0, "IBzz": 5.0, "IBxz": 0.0}, "IBzz", "rear frame"),
    ({"IHyy": 0.0661}, "IHyy", "front frame"),     # > IHxx + IHzz = 0.066
    ({"IHyy": 0.05}, "IHxx", "front frame"),       # in-plane moments 0.06, 0.006
]
LISTED = {"IR": "IRxx, IRyy", "IF": "IFxx, IFyy",
          "IB": "IBxx, IByy, IBzz, IBxz", "IH": "IHxx, IHyy, IHzz, IHxz"}


@pytest.mark.parametrize("changes, name", WHEEL_CASES + FRAME_CASES)
def test_non_physical_inertia(bench, changes, name):
    with raises_parameter(name, "positive definite", "I1 + I2 >= I3") as info:
        bench.replace(**changes)
    assert all(n.strip() in str(info.value) for n in LISTED[name[:2]].split(","))
    with raises_parameter(name, "positive definite"):  # strict or not
        bench.replace(**changes, strict_inertia=False)


@pytest.mark.parametrize("changes, name, body", TRIANGLE_CASES)
def test_triangle_inequality_warns_or_with_strict_is_an_error(bench, changes, name, body):
    with pytest.warns(InertiaWarning) as caught:
        p = bench.replace(**changes)
    assert len(caught) == 1
    message = str(caught[0].message)
    assert body in message and "I1 + I2 >= I3" in message and "strict_inertia" in message
    assert all(getattr(p, k) == v for k, v in changes.items())
    with raises_parameter(name, "positive definite", "I1 + I2 >= I3") as info:
        bench.replace(**changes, strict_inertia=True)
    assert all(n.strip() in str(info.value) for n in LISTED[name[:2]].split(","))
    with raises_parameter(name):
        WhippleParameters.from_dict({**bench.to_dict(), **changes}, strict_inertia=True)


def test_triangle_warning_names_moments_and_margin(bench):
    # IByy = 12.5 with in-plane moments 10 and 2 (IBxz = 2.4 about x-z):
    # principal moments 2, 10, 12.5 break the inequality by 0.5 kg m^2 = 4 %.
    with pytest.warns(InertiaWarning) as caught:
        bench.replace(IByy=12.5)
    message = str(caught[0].message)
    assert "2 + 10 < 12.5 kg m^2" in message and "by 0.5 kg m^2" in message
    assert "4 % of the largest" in message


def test_inertia_triangle_boundary_allowed(bench):
    # Equality is physical (a thin disc, a planar body), within 1e-9 relative.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert bench.replace(IRyy=2 * 0.0603, strict_inertia=True).IRyy == 0.1206
        assert bench.replace(IFyy=2 * 0.1405 * (1 + 5e-10), strict_inertia=True).IFyy > 0.281
        assert bench.replace(IByy=12.0, strict_inertia=True).IByy == 12.0  # = IBxx + IBzz
        assert bench.replace(IByy=8.0, strict_inertia=True).IByy == 8.0    # = 10 - 2
    with raises_parameter("IByy"):
        bench.replace(IByy=12.0 * (1 + 1e-8), strict_inertia=True)


def test_validation_runs_on_every_path(bench):
    bad = {**TABLE_1, "mF": -3.0}
    with raises_parameter("mF"):
        WhippleParameters(**bad)
    with raises_parameter("mF"):
        WhippleParameters.from_dict(bad)
    with raises_parameter("mF"):
        bench.replace(mF=-3.0)


def test_runtime_does_not_import_sympy(tmp_path, subprocess_env):
    # Away from the checkout, so that the installed package is what imports.
    code = "import sys, bikemodels.whipple.parameters; assert 'sympy' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path, env=subprocess_env)


def test_parameter_table_matches_the_generated_model():
    """The table read from the manifest file and the compiled model's are one list."""
    from bikemodels._native.whipple_toroidal import NativeModel

    generated = NativeModel().manifest["parameters"]
    assert tuple(item["name"] for item in generated) == PARAMETER_NAMES
    assert {item["name"]: item["unit"] for item in generated} == PARAMETER_UNITS
    assert set(PARAMETER_MEANINGS) == set(PARAMETER_NAMES)
