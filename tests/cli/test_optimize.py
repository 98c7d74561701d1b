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
