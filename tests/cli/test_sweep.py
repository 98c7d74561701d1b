"""``bikemodels sweep``: the CSV and JSON tables, progress on stderr, and bad
input (exit 2, one line on stderr)."""
import io
import json
import subprocess
import sys

import pandas as pd
import pytest


def test_csv_and_plot(tmp_path, subprocess_env):
    # the subprocess smoke test of the entry point
    out = subprocess.run([sys.executable, "-m", "bikemodels", "sweep", "--vary", "rcR=0:0.3:3",
                          "--vary", "rcF=0:0.02:2", "--plot", "s.png"], cwd=tmp_path,
                         capture_output=True, text=True, env=subprocess_env)
    assert out.returncode == 0, out.stderr
    frame = pd.read_csv(io.StringIO(out.stdout))
    assert len(frame) == 6 and frame.loc[0, "weave_speed"] == pytest.approx(4.2923825363, abs=1e-9)
    assert "sweep: 1/1 chunks" in out.stderr and (tmp_path / "s.png").exists()


@pytest.mark.parametrize("bad", [["--vary", "rcR=0:0.3"], ["--vary", "rcR=0:40:3"],
                                 ["--vary", "zz=0:1:2"], ["--vary", "rcR=0:0.3:3", "--workers", "0"],
                                 ["--vary", "rcR=0:0.3:3", "--plot", "x.gif"],
                                 ["--vary", "rcR=0:0.3:3", "--speeds", "5:1:1"]])
def test_cli_bad_input(run_bikemodels, bad):
    """Exit 2, one stderr line."""
    out = run_bikemodels("sweep", *bad)
    assert out.returncode == 2 and out.stdout == "", bad
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr


def test_cli_json(run_bikemodels, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = run_bikemodels("sweep", "--vary", "rcR=0:0.3:2", "--format", "json", "--quiet")
    assert out.returncode == 0 and out.stderr == ""
    data = json.loads(out.stdout)
    assert data["axes"] == {"rcR": [0.0, 0.3]} and len(data["rows"]) == 2
    assert data["rows"][1]["capsize_speed"] is None  # a 0.3 m rear crown: no capsize speed
