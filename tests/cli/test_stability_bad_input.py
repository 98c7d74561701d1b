"""Bad input to `bikemodels stability` and its API: refused clearly, never a hang.

Table-driven (issue 7 items 2-4). The CLI runs in process, through
``bikemodels.cli.main``: exit code 2, exactly one line on stderr naming what
was wrong, nothing on stdout, no file left behind. Special files (a FIFO,
/dev/zero) need no subprocess with a timeout: the readers refuse any file
that is not regular before they open it. The API cases: the error names the
user's parameter, never an internal matrix.
"""
import json
import math
import os
import time
import warnings

import numpy as np
import pytest

from bikemodels.errors import BikemodelsError, FileFormatError, InertiaWarning, ParameterError
from bikemodels.whipple import Whipple, WhippleParameters, load_parameters, stability
from bikemodels.whipple.parameters import LIMITS
from tests.paths import DATA

BENCH_TOML = (DATA / "params" / "benchmark.toml").read_text()
BROWSER = DATA / "bicycleparameters" / "BrowserBenchmark.txt"
# Generous for a loaded 2-core machine; a case typically takes well under a
# second. A 1e8-speed scan would hit it.
TIMEOUT = 60.0


def toml_with(**changes):
    """The benchmark TOML with some values replaced (raw text values)."""
    lines = []
    for line in BENCH_TOML.splitlines():
        key = line.split("=", 1)[0].strip()
        lines.append(f"{key} = {changes.pop(key)}" if key in changes else line)
    assert not changes, changes
    return "\n".join(lines) + "\n"


def make_file(tmp, name, content):
    path = tmp / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return str(path)


def fifo(tmp, name):
    path = tmp / name
    os.mkfifo(path)
    return str(path)


def symlink(tmp, name, target):
    path = tmp / name
    path.symlink_to(target)
    return str(path)


def directory(tmp, name):
    path = tmp / name
    path.mkdir()
    return str(path)


ALIAS_BOMB = "\n".join(
    ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    + [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    + ["mB: *a9"]) + "\n"
DEEP_YAML = "mB: " + "[" * 100_000 + "]" * 100_000 + "\n"
DEEP_TOML = "mB = " + "[" * 100_000 + "]" * 100_000 + "\n"

# (id, argv builder (tmp -> list), what stderr must name)
CLI_CASES = [
    ("speeds-huge-stop", lambda t: ["--speeds", "0:1e308:1e307"], "100 m/s"),
    ("speeds-huge-start", lambda t: ["--speeds", "1e150:2e150:1e149"], "100 m/s"),
    ("speeds-too-many", lambda t: ["--speeds", "0:99:0.0001"], "at most 100000"),
    ("speeds-fine-scan", lambda t: ["--speeds", "0:999999:1"], "100 m/s"),
    ("speeds-tiny-step", lambda t: ["--speeds", "0:10:1e-300"], "at most 100000"),
    ("speeds-reversed", lambda t: ["--speeds", "10:0:1"], "--speeds"),
    ("speeds-letters", lambda t: ["--speeds", "a:b:c"], "--speeds"),
    ("speeds-two-parts", lambda t: ["--speeds", "0:10"], "START:STOP:STEP"),
    ("speeds-zero-step", lambda t: ["--speeds", "0:10:0"], "STEP > 0"),
    ("speeds-nan", lambda t: ["--speeds", "nan:1:0.1"], "finite"),
    ("params-empty", lambda t: ["--params", ""], "--params"),
    ("params-missing", lambda t: ["--params", str(t / "nope.toml")], "no such file"),
    ("params-dev-zero", lambda t: ["--params", symlink(t, "zero.toml", "/dev/zero")],
     "not a regular file"),
    ("params-fifo", lambda t: ["--params", fifo(t, "pipe.toml")], "not a regular file"),
    ("params-directory", lambda t: ["--params", directory(t, "dir.toml")], "not a regular file"),
    ("params-huge-file", lambda t: ["--params", make_file(t, "big.toml", "#" * 2_000_000)],
     "1000000 bytes"),
    ("params-extension", lambda t: ["--params", make_file(t, "p.json", "{}")],
     "unsupported extension"),
    ("params-not-utf8", lambda t: ["--params", make_file(t, "p.txt", b"\xff\xfe\x00w = 1")],
     "UTF-8"),
    ("rR-1e-200", lambda t: ["--params", make_file(t, "p.toml", toml_with(rR="1e-200"))], "'rR'"),
    ("c-1e50", lambda t: ["--params", make_file(t, "p.toml", toml_with(c="1e50"))], "'c'"),
    ("g-1e308", lambda t: ["--params", make_file(t, "p.toml", toml_with(g="1e308"))], "'g'"),
    ("mB-1e308", lambda t: ["--params", make_file(t, "p.toml", toml_with(mB="1e308"))], "'mB'"),
    ("int-400-digits-toml",
     lambda t: ["--params", make_file(t, "p.toml", toml_with(mB="1" * 400))], "400 digits"),
    ("int-400-digits-txt",
     lambda t: ["--params", make_file(t, "pBenchmark.txt", "mB = " + "1" * 400 + "\n")],
     "400 digits"),
    ("yaml-alias-bomb", lambda t: ["--params", make_file(t, "p.yml", ALIAS_BOMB)], "alias"),
    ("yaml-deep", lambda t: ["--params", make_file(t, "p.yml", DEEP_YAML)], "nested"),
    ("toml-deep", lambda t: ["--params", make_file(t, "p.toml", DEEP_TOML)], "nested"),
    ("near-singular-mass", lambda t: ["--params", make_file(t, "p.toml", toml_with(
        mB="1e6", zB="-1e3", IBxx="1e6", IByy="1e6", IBzz="1e6", IBxz="0", mH="1e-6",
        IHxx="1e-300", IHyy="1e-300", IHzz="1e-300", IHxz="0", mF="1e-6", IFxx="1e-300",
        IFyy="1e-300", mR="1e-6", IRxx="1e-300", IRyy="1e-300", c="0", lam="0"))],
     "orders of magnitude"),
    ("strict-inertia", lambda t: ["--params", str(BROWSER), "--strict-inertia"], "I1 + I2 >= I3"),
    ("plot-format", lambda t: ["--plot", str(t / "a.xyz")], "unsupported figure format"),
    ("plot-no-dir", lambda t: ["--plot", str(t / "no" / "a.png")], "no such directory"),
    ("plot-is-dir", lambda t: ["--plot", directory(t, "d.png")], "not a regular file"),
    ("plot-empty", lambda t: ["--plot", ""], "empty"),
    ("rear-crown-negative", lambda t: ["--rear-crown", "-0.1"], "--rear-crown"),
    ("front-crown-nan", lambda t: ["--front-crown", "nan"], "rcF"),
    ("rear-crown-huge", lambda t: ["--rear-crown", "1e308"], "rcR"),
    ("rear-crown-text", lambda t: ["--rear-crown", "wide"], "--rear-crown"),
    ("format", lambda t: ["--format", "xml"], "--format"),
    ("unknown-option", lambda t: ["--bogus"], "--bogus"),
]


@pytest.mark.parametrize("argv, needle", [c[1:] for c in CLI_CASES],
                         ids=[c[0] for c in CLI_CASES])
def test_cli_bad_input(run_bikemodels, tmp_path, monkeypatch, argv, needle):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    args = argv(tmp_path)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    start = time.monotonic()
    proc = run_bikemodels("stability", *args)
    elapsed = time.monotonic() - start
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr[-2000:]
    assert lines[0].startswith("bikemodels stability: error: "), lines[0]
    assert needle in lines[0], (needle, lines[0])
    assert len(lines[0]) < 600, lines[0]
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing left behind
    assert elapsed < TIMEOUT


def test_good_input_warns_once_on_one_line(run_bikemodels, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    proc = run_bikemodels("stability", "--params", str(BROWSER), "--rear-crown", "0.01",
                          "--format", "json")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and "warning" in lines[0] and "rear frame" in lines[0], lines
    json.loads(proc.stdout, parse_constant=_no_constant)


def _no_constant(name):
    raise AssertionError(f"JSON has {name}: not RFC 8259")


# -- the API ---------------------------------------------------------------------

BENCH = WhippleParameters.benchmark()
API_PARAMETER_CASES = [
    ({"rR": 1e-200}, "rR"), ({"rF": 1e-200}, "rF"), ({"w": 1e300}, "w"),
    ({"c": 1e50}, "c"), ({"g": 1e308}, "g"), ({"g": 1e-300}, "g"), ({"mB": 1e308}, "mB"),
    ({"mH": 1e-300}, "mH"), ({"IBxx": 1e300}, "IBxx"), ({"zB": -1e200}, "zB"),
    ({"mB": 10 ** 400}, "mB"), ({"IHxz": -10 ** 400}, "IHxz"),
]


@pytest.mark.parametrize("changes, name", API_PARAMETER_CASES)
def test_api_parameters_name_the_users_parameter(changes, name):
    with pytest.raises(ParameterError) as info:
        BENCH.replace(**changes)
    assert info.value.parameter == name
    message = str(info.value)
    assert "\n" not in message and len(message) < 400 and "K0" not in message


def test_limits_are_inside_what_the_analysis_keeps_finite():
    """At the documented limits the matrices and eigenvalues stay finite and
    the JSON valid (issue 7.2: rR = 1e-200 gave NaN eigenvalues)."""
    lo = {n: a for n, (a, b) in LIMITS.items()}
    hi = {n: b for n, (a, b) in LIMITS.items()}
    cases = [dict(rR=lo["rR"]), dict(rR=hi["rR"]), dict(w=lo["w"], c=lo["w"] / 10),
             dict(w=hi["w"]), dict(c=hi["c"]), dict(c=lo["c"]), dict(mB=hi["mB"]),
             dict(mB=lo["mB"]), dict(g=hi["g"]), dict(g=lo["g"]), dict(zB=lo["zB"]),
             dict(xB=hi["xB"]), dict(rR=lo["rR"], rF=lo["rF"], IRxx=hi["IRxx"],
                                     IRyy=hi["IRyy"], IFxx=hi["IFxx"], IFyy=hi["IFyy"])]
    for changes in cases:
        bike = Whipple(BENCH.replace(**changes))
        r = bike.stability(np.linspace(-stability.MAX_SPEED, stability.MAX_SPEED, 201))
        assert np.isfinite(r.eigenvalues).all(), changes
        json.dumps(r.to_dict(), allow_nan=False)


def test_api_files(tmp_path):
    with pytest.raises(BikemodelsError, match="empty"):
        load_parameters("")
    os.mkfifo(tmp_path / "pipe.toml")
    with pytest.raises(FileFormatError, match="not a regular file"):
        load_parameters(tmp_path / "pipe.toml")
    (tmp_path / "big.yml").write_text("#" * 1_000_001)
    with pytest.raises(FileFormatError, match="limited to 1000000 bytes"):
        load_parameters(tmp_path / "big.yml")
    (tmp_path / "bomb.yml").write_text(ALIAS_BOMB)
    start = time.monotonic()
    with pytest.raises(FileFormatError, match="alias") as info:
        load_parameters(tmp_path / "bomb.yml")
    assert time.monotonic() - start < 5.0 and info.value.line == 2
    # anchors without aliases, and the BicycleParameters layout: fine
    (tmp_path / "anchored.yml").write_text("values: &v\n" + "".join(
        f"  {k}: {v!r}\n" for k, v in BENCH.to_dict().items()))
    assert load_parameters(tmp_path / "anchored.yml") == BENCH


def test_api_speeds():
    m = Whipple().linear_matrices()
    model = (m.M, m.C1, m.K0, m.K2, m.g)
    for speeds, fragment in (([0.0, 1e150], "100 m/s"), (np.arange(200_000.0) * 1e-4, "at most"),
                             ([1.0, math.inf], "NaN or inf"), ([2.0, 1.0], "increasing"),
                             ([], "at least one")):
        with pytest.raises(ParameterError, match=fragment) as info:
            stability.analyse(*model, speeds)
        assert info.value.parameter == "speeds"


def test_json_is_rfc_8259_for_every_shipped_bicycle():
    for path in sorted((DATA / "bicycleparameters").glob("*Benchmark.txt")):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", InertiaWarning)
            r = Whipple(load_parameters(path)).stability(np.linspace(-5, 15, 81))
        json.loads(json.dumps(r.to_dict(), allow_nan=False), parse_constant=_no_constant)
