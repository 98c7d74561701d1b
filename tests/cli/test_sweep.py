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


@pytest.mark.parametrize("bad, message", [
    (["--vary", "rcR=0:0.3:1000000000"], "at most 5,000,000 points"),  # was a MemoryError
    (["--vary", "rcR=0:0.3:1"], "N = 1 gives LO only"),  # was: LO alone, silently
    (["--vary", "rcR=0:0.3:3", "--scheduler", "127.0.0.1:abc"], "cannot connect"),
    (["--vary", "rcR=0:0.3:3", "--scheduler", "tcp://127.0.0.1:99999"], "cannot connect"),
    (["--vary", "rcR=0:0.3:2000", "--vary", "rcF=0:0.2:2000", "--quiet"], "MAX_EVALUATIONS"),
    (["--vary", "rcR=0:0.3:3", "--plot", ""], "file name is empty"),
    (["--vary", "rcR=0:0.3:3", "--plot", "dir.png"], "not a regular file"),
])
def test_cli_refuses_with_one_line(run_bikemodels, tmp_path, monkeypatch, bad, message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "dir.png").mkdir()
    out = run_bikemodels("sweep", *bad)
    assert out.returncode == 2 and out.stdout == "", bad
    assert len(out.stderr.strip().splitlines()) == 1 and message in out.stderr, out.stderr


def test_one_value_axis_with_lo_equal_hi_is_accepted(run_bikemodels):
    out = run_bikemodels("sweep", "--vary", "rcR=0.1:0.1:1", "--quiet")
    assert out.returncode == 0 and len(out.stdout.strip().splitlines()) == 2


def test_stdout_that_refuses_the_table_leaves_no_plot(run_bikemodels, tmp_path, monkeypatch):
    """> /dev/full: exit 2, and the figure written before the table is removed."""
    monkeypatch.chdir(tmp_path)

    class Full:
        def write(self, text):
            raise OSError(28, "No space left on device")

        def flush(self):
            pass

    import sys
    monkeypatch.setattr(sys, "stdout", Full())
    out = run_bikemodels("sweep", "--vary", "rcR=0:0.3:3", "--quiet", "--plot", "s.png")
    assert out.returncode == 2 and "No space left on device" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1  # no "plot written" for a removed plot
    assert list(tmp_path.iterdir()) == []
