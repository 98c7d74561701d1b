"""Tests of bikemodels.whipple.parameters: values, validation rules and file loaders."""
import ast
import dataclasses
import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

from bikemodels.errors import FileFormatError, InertiaWarning, ParameterError
from bikemodels.whipple.parameters import (
    IGNORED_KEYS,
    PARAMETER_MEANINGS,
    PARAMETER_NAMES,
    PARAMETER_UNITS,
    WhippleParameters,
    load_parameters,
)
from tests.paths import PARAMS as DATA, ROOT

BAD = DATA / "bad"

# Meijaard et al. (2007) Table 1, typed in again from the paper's table
# (tests/data/published/whipple.md) rather than taken from the module.
TABLE_1 = {
    "w": 1.02, "c": 0.08, "lam": math.pi / 10, "g": 9.81,
    "rR": 0.3, "mR": 2.0, "IRxx": 0.0603, "IRyy": 0.12,
    "xB": 0.3, "zB": -0.9, "mB": 85.0,
    "IBxx": 9.2, "IByy": 11.0, "IBzz": 2.8, "IBxz": 2.4,
    "xH": 0.9, "zH": -0.7, "mH": 4.0,
    "IHxx": 0.05892, "IHyy": 0.06, "IHzz": 0.00708, "IHxz": -0.00756,
    "rF": 0.35, "mF": 3.0, "IFxx": 0.1405, "IFyy": 0.28,
}
ORDER = ("w c lam g rR mR IRxx IRyy xB zB mB IBxx IByy IBzz IBxz "
         "xH zH mH IHxx IHyy IHzz IHxz rF mF IFxx IFyy rcR rcF").split()


@pytest.fixture
def bench():
    return WhippleParameters.benchmark()


def raises_parameter(name, *fragments):
    """Context manager: ParameterError naming ``name`` (and the fragments)."""
    class _Check:
        def __enter__(self):
            self._ctx = pytest.raises(ParameterError)
            self.info = self._ctx.__enter__()
            return self.info

        def __exit__(self, *exc):
            handled = self._ctx.__exit__(*exc)
            err = self.info.value
            assert err.parameter == name, str(err)
            assert repr(name) in str(err), str(err)
            for fragment in fragments:
                assert fragment in str(err), (fragment, str(err))
            return handled
    return _Check()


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


def test_validation_runs_on_every_path(tmp_path):
    bad = {**TABLE_1, "mF": -3.0}
    with raises_parameter("mF"):
        WhippleParameters(**bad)
    with raises_parameter("mF"):
        WhippleParameters.from_dict(bad)
    f = tmp_path / "p.toml"
    f.write_text("".join(f"{k} = {v!r}\n" for k, v in bad.items()))
    with raises_parameter("mF", f"line {ORDER.index('mF') + 1}"):
        load_parameters(f)


# -- loaders on the fixtures --------------------------------------------------
@pytest.mark.parametrize("name", [
    "BenchmarkBenchmark.txt", "benchmark_extras_no_g.txt", "benchmark.toml",
    "benchmark-benchmark.yml", "benchmark_flat.yaml"])
def test_fixture_gives_benchmark(bench, name):
    loaded = load_parameters(DATA / name)
    assert loaded == bench
    assert np.array_equal(loaded.to_array(), bench.to_array())


def test_str_path_and_crowned_toml(bench):
    assert load_parameters(str(DATA / "crowned.toml")) == bench.with_crowns(0.05, 0.4)


def test_text_g_defaults_to_9_81(tmp_path):
    lines = (DATA / "BenchmarkBenchmark.txt").read_text().splitlines()
    f = tmp_path / "NoGBenchmark.txt"
    f.write_text("\n".join(l for l in lines if not l.startswith("g ")) + "\n")
    assert load_parameters(f).g == 9.81
    assert "g =" not in f.read_text()


def test_toml_and_yaml_have_no_g_default(tmp_path):
    with pytest.raises(FileFormatError) as info:
        load_parameters(BAD / "missing_g.toml")
    assert info.value.key == "g" and "g" in str(info.value)
    f = tmp_path / "p.yaml"
    f.write_text("".join(f"{k}: {v!r}\n" for k, v in TABLE_1.items() if k != "g"))
    with pytest.raises(FileFormatError, match="missing parameter.* g"):
        load_parameters(f)


def test_text_format_details(tmp_path, bench):
    body = "\n".join(f"{k}={v!r} +/- 1e-3   # trailing comment"
                     for k, v in TABLE_1.items())
    f = tmp_path / "Spaced.txt"
    f.write_text("\ufeff# BOM, then comments and blank lines\n\n" + body + "\n\n")
    assert load_parameters(f) == bench


def test_yaml_plain_exponent_is_a_number(tmp_path, bench):
    # PyYAML reads unquoted 1e-3 as a string (YAML 1.1); we accept it.
    f = tmp_path / "p.yml"
    f.write_text("".join(f"{k}: {v!r}\n" for k, v in TABLE_1.items()) + "rcR: 3e-2\n")
    assert load_parameters(f) == bench.with_crowns(rear=0.03)


def test_ignored_keys_are_documented():
    for key in ("v", "IRzz", "IFzz", "yB", "yH", "IBxy", "mG", "IGxz", "mS", "ISzz"):
        assert IGNORED_KEYS[key]["why"]
    assert not set(IGNORED_KEYS) & set(PARAMETER_NAMES)


def test_yaml_ignored_key_checked(tmp_path):
    f = tmp_path / "p.yml"
    f.write_text("".join(f"{k}: {v!r}\n" for k, v in TABLE_1.items()) + "IFzz: 0.2\n")
    with pytest.raises(FileFormatError) as info:
        load_parameters(f)
    assert (info.value.line, info.value.key) == (27, "IFzz")
    assert "IFxx" in str(info.value)


# -- file errors ----------------------------------------------------------------
FILE_ERRORS = [
    # file, line, key, fragments of the message
    ("unknown_key.txt", 5, "IBxq", ["unknown key"]),
    ("duplicate_key.txt", 28, "mB", ["line 17", "line 28", "duplicate"]),
    ("bad_value.txt", 16, "lam", ["'pi/10'", "not a plain number"]),
    ("bad_uncertainty.txt", 14, "c", ["'abc'"]),
    ("no_equals.txt", 23, None, ["name = value", "'w 1.02'"]),
    ("comma_values.txt", 23, "w", ["comma"]),
    ("missing.txt", None, "mB", ["missing", "mB", "IFyy"]),
    ("irzz_differs.txt", 28, "IRzz", ["IRxx", "axisymmetric"]),
    ("yb_nonzero.txt", 28, "yB", ["symmetric"]),
    ("flywheel.txt", 28, "mD", ["unknown key"]),
    ("duplicate.toml", 30, "mB", ["line 12", "line 30", "duplicate"]),
    ("unknown.toml", 30, "v", ["unknown key"]),     # our TOML is strict
    ("syntax.toml", 4, None, ["invalid TOML"]),
    ("string.toml", 12, "mB", ["not a number"]),
    ("missing_g.toml", None, "g", ["missing"]),
    ("duplicate.yml", 35, "mB", ["line 23", "line 35", "duplicate"]),
    ("unknown.yml", 35, "IBxq", ["unknown key"]),
    ("quoted.yml", 23, "mB", ["not a number"]),
    ("expression.yml", 22, "lam", ["'pi/10'", "not a number"]),
    ("principal.yml", 2, "parameterization", ["'principal'", "benchmark"]),
    ("metadata.yml", 2, "speed", ["unknown key"]),
    ("syntax.yml", 23, None, ["invalid YAML"]),
    ("not_mapping.yml", 2, None, ["mapping"]),
    ("empty.yaml", None, None, ["mapping"]),
]


@pytest.mark.parametrize("name, line, key, fragments", FILE_ERRORS)
def test_file_errors(name, line, key, fragments):
    path = BAD / name
    with pytest.raises(FileFormatError) as info:
        load_parameters(path)
    err = info.value
    assert (err.path, err.line, err.key) == (str(path), line, key), str(err)
    message = str(err)
    assert "\n" not in message
    assert message.startswith(f"{path}:{line}" if line else str(path))
    detail = message[len(str(path)):]  # the file name must not satisfy the checks
    for fragment in fragments:
        assert fragment in detail, (fragment, message)


@pytest.mark.parametrize("name, param, line", [
    ("negative_mass.txt", "mB", 17),
    ("nan.txt", "IBxz", 3),
    ("negative_crown.toml", "rcR", 28),
    ("flat_nan.yaml", "w", 2),
])
def test_out_of_range_value_in_file_names_its_line(name, param, line):
    path = BAD / name
    with raises_parameter(param, f"(in {path}, line {line})"):
        load_parameters(path)


@pytest.mark.parametrize("value", ["pi/10", "0x1F", "1_000", "", "1.0.0", "one",
                                   "1.0+/-", "1.0+/-0.1+/-0.1", "1.0+/--0.1"])
def test_text_unparsable_values(tmp_path, value):
    lines = [f"{k} = {v!r}" for k, v in TABLE_1.items()]
    lines[4] = f"rR = {value}"
    f = tmp_path / "BadBenchmark.txt"
    f.write_text("\n".join(lines) + "\n")
    with pytest.raises(FileFormatError) as info:
        load_parameters(f)
    assert (info.value.line, info.value.key) == (5, "rR")


@pytest.mark.parametrize("value", ["yes", "[1.0]", "{a: 1}", "null", "'0.3'"])
def test_yaml_non_numbers(tmp_path, value):
    f = tmp_path / "p.yaml"
    f.write_text("".join(f"{k}: {value if k == 'rR' else repr(v)}\n"
                         for k, v in TABLE_1.items()))
    with pytest.raises(FileFormatError) as info:
        load_parameters(f)
    assert (info.value.line, info.value.key) == (5, "rR")


def test_toml_unknown_key_beside_values_table(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("title = 'x'\n[values]\n"
                 + "".join(f"{k} = {v!r}\n" for k, v in TABLE_1.items()))
    with pytest.raises(FileFormatError) as info:
        load_parameters(f)
    assert (info.value.line, info.value.key) == (1, "title")


def test_missing_file(tmp_path):
    path = tmp_path / "nope.toml"
    with pytest.raises(FileFormatError, match="no such file") as info:
        load_parameters(path)
    assert info.value.path == str(path) and info.value.line is None


def test_unsupported_extension(tmp_path):
    path = tmp_path / "p.json"
    path.write_text("{}")
    with pytest.raises(FileFormatError, match="unsupported extension '.json'"):
        load_parameters(path)


def test_runtime_does_not_import_sympy(tmp_path, subprocess_env):
    # Away from the checkout, so that the installed package is what imports.
    code = "import sys, bikemodels.whipple.parameters; assert 'sympy' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path, env=subprocess_env)


def test_parameter_table_matches_the_generated_model():
    """The runtime table and the codegen model's ordered parameter list are one list."""
    from bikemodels._native.whipple_toroidal import NativeModel

    from bikemodels.whipple.parameters import PARAMETER_MEANINGS, PARAMETER_NAMES, PARAMETER_UNITS

    generated = NativeModel().manifest["parameters"]
    assert tuple(item["name"] for item in generated) == PARAMETER_NAMES
    assert {item["name"]: item["unit"] for item in generated} == PARAMETER_UNITS
    assert set(PARAMETER_MEANINGS) == set(PARAMETER_NAMES)
