"""Bad input to the tyre library and to ``bikemodels tyre``: refused by name,
never a NaN, a traceback or a hang.

The CLI cases run ``bikemodels tyre`` in subprocesses (cwd away from the
checkout, a timeout each) and hold every one to the project's rule: exit
code 2, exactly one line on stderr naming what was wrong, nothing on stdout.
"""
import json
import math
import os
import shutil
import subprocess
import sys
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from bikemodels.errors import FileFormatError, ParameterError
from bikemodels.tyre import (BICYCLE_TYRE_PATH, MAX_TIR_BYTES, MagicFormula, TyreFileWarning,
                             fit_mf_to_burckhardt, load_bicycle_tyre, parse_tir, read_tir)
from bikemodels.tyre.magic_formula import EXPECTED_KEYS, LOAD_LIMIT, SLIP_LIMIT
from bikemodels.tyre.native import NativeMagicFormula
from tests.paths import TIR_DIR

VW = TIR_DIR / "chrono_mf_185_80R14.tir"
MF61 = TIR_DIR / "briann92_mf61_example.tir"
COMPLETE = [BICYCLE_TYRE_PATH, VW, MF61, TIR_DIR / "chrono_335_65R22_5_G275MSA_60psi.tir"]
TIMEOUT = 30.0  # s per command: each should take about one second (Python start-up)


def _replaced(text, key, value):
    """``text`` with the value of ``key`` replaced (first occurrence)."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.split("=")[0].strip().upper() == key:
            lines[i] = f"{key} = {value}"
            return "\n".join(lines) + "\n"
    raise AssertionError(f"{key} not in the file")


def _truncated_vw():
    """The VW file cut after line 127 (PKX1), inside [LONGITUDINAL_COEFFICIENTS]."""
    return "\n".join(VW.read_text(encoding="latin-1").splitlines()[:127]) + "\n"


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Bad and odd tyre files, made once."""
    folder = tmp_path_factory.mktemp("tyre_files")
    text = BICYCLE_TYRE_PATH.read_text()
    made = {
        "pkx3": _replaced(text, "PKX3", "1e300"),
        "pkx1": _replaced(text, "PKX1", "-20"),
        "pdx1_huge": _replaced(text, "PDX1", "1e300"),
        "truncated": _truncated_vw(),
        "garbage": "\x00\x01binary\xff junk\n",
    }
    paths = {}
    for name, content in made.items():
        paths[name] = folder / f"{name}.tir"
        paths[name].write_text(content, encoding="latin-1")
    paths["big"] = folder / "big.tir"
    with paths["big"].open("wb") as handle:  # sparse: no disk used
        handle.truncate(MAX_TIR_BYTES + 1)
    if hasattr(os, "mkfifo"):
        paths["fifo"] = folder / "pipe.tir"
        os.mkfifo(paths["fifo"])
    paths["folder"] = folder
    return paths


def _cli(args, cwd):
    exe = shutil.which("bikemodels", path=os.path.dirname(sys.executable)) or "bikemodels"
    return subprocess.run([exe, "tyre", *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, timeout=TIMEOUT)


# (id, arguments with {bike}, {vw} or {name} for a file of the fixture, words in the error)
BAD_CLI = [
    ("missing file", ["{folder}/nope.tir"], "no such file"),
    ("a directory", ["{folder}"], "a directory"),
    ("dev zero", ["/dev/zero"], "not a regular file"),
    ("named pipe", ["{fifo}"], "not a regular file"),
    ("file above the size limit", ["{big}"], "MAX_TIR_BYTES"),
    ("binary garbage", ["{garbage}"], "garbage.tir"),
    ("huge load", ["{bike}", "--fz", "1e200"], "'--fz'"),
    ("huge slip", ["{bike}", "--kappa", "1e308"], "'--kappa'"),
    ("overflowing load", ["{bike}", "--fz", "1e400"], "not a finite number"),
    ("400-digit load", ["{bike}", "--fz", "9" * 400], "'--fz'"),
    ("negative load", ["{bike}", "--fz", "-5"], "must not be negative"),
    ("empty load list", ["{bike}", "--fz", ""], "'--fz'"),
    ("too many loads", ["{bike}", "--fz", ",".join(["500"] * 51)], "at most 50"),
    ("too many slips", ["{bike}", "--kappa", ",".join(["0.1"] * 10_001)], "at most 10000"),
    ("nan slip", ["{bike}", "--kappa", "nan"], "'--kappa'"),
    ("no grip at a huge load", ["{vw}", "--fz", "100000"], "'--fz'"),
    ("plot format", ["{bike}", "--plot", "{folder}/a.xyz"], ".png"),
    ("plot folder", ["{bike}", "--plot", "{folder}/no/such/a.png"], "no such folder"),
    ("PKX3 = 1e300", ["{pkx3}"], "'PKX3'"),
    ("PKX1 = -20", ["{pkx1}"], "push forward"),
    ("PDX1 = 1e300", ["{pdx1_huge}"], "'PDX1'"),
    ("strict, truncated", ["{truncated}", "--strict"], "PKX2"),
    ("unknown grip", ["{bike}", "--grip", "ice"], "--grip"),
    ("unknown format", ["{bike}", "--format", "xml"], "--format"),
    ("unknown option", ["{bike}", "--speed", "3"], "--speed"),
]


def test_bad_command_lines(files, tmp_path):
    names = {k: v for k, v in files.items()} | {"bike": BICYCLE_TYRE_PATH, "vw": VW}
    cases = [case for case in BAD_CLI if "{fifo}" not in case[1] or "fifo" in files]

    def one(case):
        label, args, words = case
        return label, words, _cli([a.format(**names) for a in args], tmp_path)

    with ThreadPoolExecutor(max_workers=2) as pool:  # two cores
        results = list(pool.map(one, cases))
    failures = []
    for label, words, proc in results:
        lines = proc.stderr.splitlines()
        if not (proc.returncode == 2 and proc.stdout == "" and len(lines) == 1
                and words in proc.stderr and "Traceback" not in proc.stderr
                and ("nan" not in proc.stderr.lower() or label == "nan slip")):
            failures.append(f"{label}: exit {proc.returncode}, stdout {proc.stdout[:80]!r}, "
                            f"stderr {proc.stderr[-300:]!r}")
    assert not failures, "\n".join(failures)
    assert not (tmp_path / "a.xyz").exists() and not (files["folder"] / "a.xyz").exists()


def test_huge_load_names_the_load_not_pdx1(tmp_path):
    proc = _cli([VW, "--fz", "100000"], tmp_path)
    assert proc.returncode == 2
    assert "'--fz'" in proc.stderr and "100000 N" in proc.stderr
    assert "parameter 'PDX1'" not in proc.stderr


def test_truncated_file_warns_in_one_line_and_still_answers(files, tmp_path):
    proc = _cli([files["truncated"], "--fz", "3800", "--kappa=-0.1", "--format", "json"],
                tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("bikemodels tyre: warning:")
    for key in ("PKX2", "PKX3", "PHX1", "PHX2", "PVX1", "PVX2", "PTX1", "QSY1"):
        assert key in lines[0]
    json.loads(proc.stdout)


def test_json_is_strict_json_and_plot_says_where(tmp_path):
    target = tmp_path / "fx.svg"
    proc = _cli([BICYCLE_TYRE_PATH, "--format", "json", "--kappa", f"-{SLIP_LIMIT:g},0,"
                 f"{SLIP_LIMIT:g}", "--fz", f"0,{LOAD_LIMIT * 500:g}", "--plot", target],
                tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout, parse_constant=lambda name: pytest.fail(f"{name} in JSON"))
    assert np.all(np.isfinite(data["fx"]))
    assert proc.stderr == f"plot written to {target}\n"
    assert target.read_bytes().lstrip().startswith(b"<?xml")


def test_default_slips_show_the_driving_peak():
    from bikemodels.tyre.cli import DEFAULT_KAPPA

    mf = MagicFormula(load_bicycle_tyre())
    kappa = np.linspace(-1.0, 1.0, 20001)
    fx = mf.fx0(kappa, 500.0)
    k_drive, k_brake = kappa[np.argmax(fx)], kappa[np.argmin(fx)]
    assert k_drive > 0 and k_brake < 0
    # a listed slip on each side past its peak, and one before it
    for peak in (k_drive, k_brake):
        listed = np.array(DEFAULT_KAPPA) * np.sign(peak)
        assert np.any(listed > abs(peak)) and np.any((listed > 0) & (listed < abs(peak)))


# --------------------------------------------------------------------- library
@pytest.fixture(scope="module")
def bike():
    return MagicFormula(load_bicycle_tyre())


def test_loads_and_slips_beyond_the_limits_are_refused_by_name(bike):
    limit = bike.load_limit()
    assert limit == LOAD_LIMIT * 500.0
    for call in (lambda: bike.fx0(-0.1, 1e200), lambda: bike.slip_stiffness(1e200),
                 lambda: bike.relaxation_length(1e200),
                 lambda: bike.my(1e200, 5.0), lambda: bike.fx0(-0.1, limit * 1.0001)):
        with pytest.raises(ParameterError, match="'fz'.*limit"):
            call()
    with pytest.raises(ParameterError, match="'kappa'"):
        bike.fx0(1e308, 500.0)
    with pytest.raises(ParameterError, match="'gamma'"):
        bike.fx0(-0.1, 500.0, gamma=4.0)


def test_at_the_limits_the_force_is_finite_and_saturates(bike):
    # At |kappa| = SLIP_LIMIT the Magic Formula is on its sliding asymptote:
    # with x = (1 - E) B k + E pi/2 (atan(B k) -> pi/2), atan(x) = pi/2 - 1/x + O(x^-3),
    # so Fx -> D sin(C (pi/2 - 1/x)) (E < 1); here x ~ 2000, the neglected terms ~1e-10.
    # The largest allowed load gives finite numbers too.
    c = bike.coefficients
    fz = np.array([0.0, 500.0, bike.load_limit()])
    fx = bike.fx0(np.array([-SLIP_LIMIT, SLIP_LIMIT])[:, None], fz[None, :])
    assert np.all(np.isfinite(fx))
    b = c["PKX1"] / (c["PCX1"] * c["PDX1"])  # Bx = Kxk / (C D) at FNOMIN (no load terms)
    x = (1.0 - c["PEX1"]) * b * SLIP_LIMIT + c["PEX1"] * np.pi / 2
    sliding = c["PDX1"] * 500.0 * np.sin(c["PCX1"] * (np.pi / 2 - 1.0 / x))
    assert fx[1, 1] == pytest.approx(sliding, rel=1e-6)
    assert fx[0, 1] == pytest.approx(-sliding, rel=1e-6)  # no shifts: odd


@pytest.mark.parametrize("key, value, words", [
    ("PKX3", 10.0, "overflow"),
    ("PKX3", 1e300, "limit"),
    ("PTX3", -50.0, "overflow"),
    ("PKX1", -20.0, "push forward"),
    ("PKX1", 0.0, "push forward"),
    ("PDX1", 1e300, "limit"),
    ("LMUX", 1e300, "limit"),
])
def test_coefficients_that_would_give_nan_or_a_wrong_sign_are_refused(bike, key, value, words):
    with pytest.raises(ParameterError, match=f"'{key}'.*{words}"):
        bike.with_coefficients(**{key: value})


def test_a_coefficient_from_a_file_is_refused_with_its_line():
    text = _replaced(BICYCLE_TYRE_PATH.read_text(), "PKX3", "1e300")
    line = 1 + next(i for i, s in enumerate(text.splitlines()) if s.startswith("PKX3"))
    with pytest.raises(ParameterError, match=f"'PKX3'.*line {line}"):
        MagicFormula(parse_tir(text, "cut.tir"))


def test_a_load_where_the_file_has_no_friction_names_the_load():
    vw = MagicFormula(read_tir(VW))  # PDX2 < 0: mux = 0 near 14.7 x FNOMIN
    c = vw.coefficients
    zero = c["FNOMIN"] * (1.0 - c["PDX1"] / c["PDX2"])
    assert vw.fx0(-0.1, 0.99 * zero) < 0.0  # still braking just below
    with pytest.raises(ParameterError, match="parameter 'fz': friction mux"):
        vw.fx0(-0.1, 1.01 * zero)


def test_native_path_refuses_the_same_and_never_returns_nan(bike):
    native = NativeMagicFormula(bike)
    with pytest.raises(ParameterError, match="'fz'"):
        native.fx0(-0.1, 1e200)
    with pytest.raises(ParameterError, match="'kappa'"):
        native.fx0(np.nan, 500.0)
    mf61 = NativeMagicFormula(MagicFormula(read_tir(MF61)))  # no LONGITUDINAL_STIFFNESS
    with pytest.raises(ParameterError, match="LONGITUDINAL_STIFFNESS"):
        mf61.evaluate(-0.1, 1500.0)
    fx0, kxk = mf61.evaluate(-0.1, 1500.0, outputs=("fx0", "kxk"))
    assert np.isfinite(fx0) and kxk > 0
    with pytest.raises(ParameterError, match="'fz'"):
        NativeMagicFormula(MagicFormula(read_tir(VW))).fx0(-0.1, 60_000.0)


# --------------------------------------------------------------------- .tir files
def test_files_that_are_not_regular_are_refused_without_blocking(files):
    for name in ("fifo", "folder"):
        if name in files:
            with pytest.raises(FileFormatError, match="not a regular file|a directory"):
                read_tir(files[name])
    with pytest.raises(FileFormatError, match="MAX_TIR_BYTES"):
        read_tir(files["big"])
    with pytest.raises(FileFormatError, match="no such file"):
        read_tir(files["folder"] / "nope.tir")


@pytest.mark.parametrize("path", COMPLETE, ids=[p.name for p in COMPLETE])
def test_complete_files_load_without_a_warning(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error", TyreFileWarning)
        MagicFormula(read_tir(path))


def test_truncated_file_names_exactly_the_coefficients_that_fell_back():
    full, cut = read_tir(VW), parse_tir(_truncated_vw(), "cut.tir")
    lost = {k for k in EXPECTED_KEYS["5.2"] if full.has(k) and not cut.has(k)}
    assert {"PKX2", "PKX3", "PHX1", "PVX2", "PTX1"} <= lost  # the lines after the cut
    with pytest.warns(TyreFileWarning) as record:
        tyre = MagicFormula(cut)
    assert len(record) == 1
    message = str(record[0].message)
    named = {k for k in EXPECTED_KEYS["5.2"] if f"{k} = " in message}
    assert named == lost and set(tyre.defaulted) == lost
    assert tyre.fx0(-0.1, 1900.0) != pytest.approx(MagicFormula(full).fx0(-0.1, 1900.0),
                                                   rel=1e-3)  # why it matters
    with pytest.raises(FileFormatError, match="cut.tir.*PKX2"):
        MagicFormula(cut, strict=True)


# --------------------------------------------------------------------- fit
def test_fit_result_is_short_and_says_how_it_ended(bike):
    result = fit_mf_to_burckhardt(bike, "good", braking=True)
    assert result.success and result.max_error < 0.02  # good grip: 1.75 % (README: 1.1-2.1 % of peak over the grips)
    assert "maximum number of function evaluations" not in result.message
    text = repr(result)
    assert "\n" not in text and len(text) < 300 and "PKX1=" in text and "max_error=" in text
    assert math.isfinite(result.max_error)


def test_vertical_force_refuses_overflow_by_name():
    from bikemodels.tyre import vertical_force

    assert vertical_force(0.0025, 0.1, 200e3, 1e3)[0] == pytest.approx(600.0)
    with pytest.raises(ParameterError, match="'deflection'"):
        vertical_force(1e300, 1e300, 1e10, 1e10)  # would be inf


def test_slip_rate_refuses_overflow_by_name(bike):
    from bikemodels.tyre import TransientSlip

    slip = TransientSlip(bike)
    assert np.isfinite(slip.rate(-0.05, 5.0, 0.3, 500.0))
    with pytest.raises(ParameterError, match="'vx'"):
        slip.rate(-0.9, 1e308, 1e308, 500.0)
