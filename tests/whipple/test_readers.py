"""Tests of bikemodels.whipple.readers: the parameter file loaders and their errors."""
import numpy as np
import pytest

from bikemodels.errors import FileFormatError
from bikemodels.whipple.parameters import PARAMETER_NAMES, WhippleParameters
from bikemodels.whipple.readers import IGNORED_KEYS, load_parameters
from tests.paths import PARAMS as DATA
from tests.whipple.parameter_checks import ORDER, TABLE_1, raises_parameter

BAD = DATA / "bad"


@pytest.fixture
def bench():
    return WhippleParameters.benchmark()


def test_loaded_values_are_validated_and_name_their_line(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("".join(f"{k} = {v!r}\n" for k, v in {**TABLE_1, "mF": -3.0}.items()))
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
