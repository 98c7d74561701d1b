"""Bad input to ``bikemodels tyre``: refused by name, never a NaN, a
traceback or a hang.

Every case is held to the project's rule: exit code 2, exactly one line on
stderr naming what was wrong, nothing on stdout. In process
(``run_bikemodels``): the named pipe and /dev/zero need no subprocess with a
timeout, as the reader refuses any file that is not regular before it opens
it. test_json_is_strict_json_and_plot_says_where runs the installed
``bikemodels`` script: the subprocess smoke test of the entry point.
"""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from bikemodels.tyre import BICYCLE_TYRE_PATH
from bikemodels.tyre.magic_formula import LOAD_LIMIT, SLIP_LIMIT
from tests.tyre.bad_files import VW, make_bad_files



@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Bad and odd tyre files, made once."""
    return make_bad_files(tmp_path_factory.mktemp("tyre_files"))


@pytest.fixture
def tyre(run_bikemodels, tmp_path, monkeypatch):
    """``bikemodels tyre ARGS...`` run in tmp_path."""
    monkeypatch.chdir(tmp_path)
    return lambda *args: run_bikemodels("tyre", *args)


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


def test_bad_command_lines(tyre, files, tmp_path):
    names = {k: v for k, v in files.items()} | {"bike": BICYCLE_TYRE_PATH, "vw": VW}
    cases = [case for case in BAD_CLI if "{fifo}" not in case[1] or "fifo" in files]
    failures = []
    for label, args, words in cases:
        proc = tyre(*[a.format(**names) for a in args])
        lines = proc.stderr.splitlines()
        if not (proc.returncode == 2 and proc.stdout == "" and len(lines) == 1
                and words in proc.stderr and "Traceback" not in proc.stderr
                and ("nan" not in proc.stderr.lower() or label == "nan slip")):
            failures.append(f"{label}: exit {proc.returncode}, stdout {proc.stdout[:80]!r}, "
                            f"stderr {proc.stderr[-300:]!r}")
    assert not failures, "\n".join(failures)
    assert not (tmp_path / "a.xyz").exists() and not (files["folder"] / "a.xyz").exists()


def test_huge_load_names_the_load_not_pdx1(tyre):
    proc = tyre(VW, "--fz", "100000")
    assert proc.returncode == 2
    assert "'--fz'" in proc.stderr and "100000 N" in proc.stderr
    assert "parameter 'PDX1'" not in proc.stderr


def test_truncated_file_warns_in_one_line_and_still_answers(tyre, files):
    proc = tyre(files["truncated"], "--fz", "3800", "--kappa=-0.1", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("bikemodels tyre: warning:")
    for key in ("PKX2", "PKX3", "PHX1", "PHX2", "PVX1", "PVX2", "PTX1", "QSY1"):
        assert key in lines[0]
    json.loads(proc.stdout)


def test_json_is_strict_json_and_plot_says_where(tmp_path, subprocess_env):
    exe = shutil.which("bikemodels", path=os.path.dirname(sys.executable)) or "bikemodels"
    target = tmp_path / "fx.svg"
    proc = subprocess.run([exe, "tyre", str(BICYCLE_TYRE_PATH), "--format", "json", "--kappa",
                           f"-{SLIP_LIMIT:g},0,{SLIP_LIMIT:g}", "--fz", f"0,{LOAD_LIMIT * 500:g}",
                           "--plot", str(target)], cwd=tmp_path, capture_output=True, text=True,
                          env=subprocess_env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout, parse_constant=lambda name: pytest.fail(f"{name} in JSON"))
    assert np.all(np.isfinite(data["fx"]))
    assert proc.stderr == f"plot written to {target}\n"
    assert target.read_bytes().lstrip().startswith(b"<?xml")
