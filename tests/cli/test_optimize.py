"""``bikemodels optimize``: JSON output, exit codes 0 (converged), 1 (failed,
IPOPT's reason printed) and 2 (bad input, one line on stderr)."""
import json
import subprocess
import sys

import pytest


def test_json_and_plot(tmp_path, subprocess_env):
    # the subprocess smoke test of the entry point
    out = subprocess.run([sys.executable, "-m", "bikemodels", "optimize", "--objective",
                          "min-weave-speed", "--vary", "rcR=0:0.3", "--vary", "rcF=0:0.2",
                          "--constraint", "capsize_speed>=6", "--format", "json",
                          "--plot", "opt.png"], cwd=tmp_path, capture_output=True, text=True,
                         env=subprocess_env)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in ("status", "optimum", "objective", "weave_speed", "capsize_speed", "multipliers"):
        assert key in data
    assert data["status"] == "converged" and set(data["optimum"]) == {"rcR", "rcF"}
    assert (tmp_path / "opt.png").stat().st_size > 1000


def test_failed_exits_1_with_ipopts_reason(run_bikemodels):
    failed = run_bikemodels("optimize", "--objective", "min-weave-speed", "--vary", "rcR=0:0.3",
                            "--max-iter", "1", "--format", "json")
    assert failed.returncode == 1
    assert json.loads(failed.stdout)["status"] == "failed"
    assert "Maximum_Iterations_Exceeded" in failed.stdout


@pytest.mark.parametrize("args", [
    ["--objective", "fastest", "--vary", "rcR=0:0.3"],
    ["--objective", "max-margin:6:3", "--vary", "rcR=0:0.3"],
    ["--objective", "min-weave-speed", "--vary", "rcR=0"],
    ["--objective", "min-weave-speed", "--vary", "rcR=0:0.3", "--constraint", "speed>=1"],
    ["--objective", "min-weave-speed", "--vary", "rcR=0:100"],
    ["--objective", "min-weave-speed", "--vary", "rcR=0:0.3", "--params", "missing.toml"],
])
def test_cli_bad_input(run_bikemodels, monkeypatch, tmp_path, args):
    """Exit 2, one stderr line."""
    monkeypatch.chdir(tmp_path)
    out = run_bikemodels("optimize", *args)
    assert out.returncode == 2 and out.stdout == ""
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr


@pytest.mark.parametrize("args", [
    ["--objective", "max-stable-range:1e308", "--vary", "rcR=0:0.3"],
    ["--objective", "max-margin:0:1e308", "--vary", "rcR=0:0.3"],
    ["--objective", "min-weave-speed", "--vary", "rcR=0:0.3", "--constraint", "capsize_speed>=1e308"],
    ["--objective", "min-weave-speed", "--vary", "rcR=0:0.3", "--constraint", "weave_speed<=1e300"],
    ["--objective", "min-weave-speed", "--vary", "rcR=0:1e308"],
])
def test_overflowing_speeds_and_bounds_are_refused(run_bikemodels, args):
    """Speeds past stability.MAX_SPEED (1e308 overflowed in the check grid)."""
    out = run_bikemodels("optimize", *args)
    assert out.returncode == 2 and out.stdout == ""
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr


@pytest.mark.parametrize("plot", ["nodir/opt.png", "dir.png", "", "opt.gif"])
def test_a_bad_plot_path_is_refused_before_computing(run_bikemodels, monkeypatch, tmp_path, plot):
    # was: the whole result on stdout, then exit 2 at the plot
    monkeypatch.chdir(tmp_path)
    (tmp_path / "dir.png").mkdir()
    out = run_bikemodels("optimize", "--objective", "min-weave-speed", "--vary", "rcR=0:0.3",
                         "--plot", plot)
    assert out.returncode == 2 and out.stdout == ""
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["dir.png"]


def test_an_unwritable_plot_directory_is_refused_before_computing(run_bikemodels, tmp_path):
    import os
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    if os.access(locked, os.W_OK):  # root writes anywhere
        pytest.skip("the tests run as a user who can write into a read-only directory")
    out = run_bikemodels("optimize", "--objective", "min-weave-speed", "--vary", "rcR=0:0.3",
                         "--plot", locked / "opt.png")
    assert out.returncode == 2 and out.stdout == "" and "not writable" in out.stderr
