"""``bikemodels brake``: output layouts and exit codes (run away from the checkout).

In process (``run_bikemodels``) but for test_json_layout, the subprocess
smoke test of the entry point.
"""
import json
import subprocess
import sys

import numpy as np
import pytest


@pytest.fixture
def brake(run_bikemodels, tmp_path, monkeypatch):
    """``bikemodels brake ARGS...`` run in tmp_path."""
    monkeypatch.chdir(tmp_path)
    return lambda *args: run_bikemodels("brake", *args)


def test_json_layout(tmp_path, subprocess_env):
    out = subprocess.run([sys.executable, "-m", "bikemodels", "brake", "--speed", "20",
                          "--pressure", "trapezoid:1500,100,0.3", "--grip", "worst",
                          "--format", "json", "--plot", "run.png"], cwd=tmp_path,
                         capture_output=True, text=True, env=subprocess_env)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"events", "summary", "signals"}
    assert set(data["events"]) == {"front_lockup", "rear_liftoff", "rear_landing", "nose_over"}
    lock = data["events"]["front_lockup"]
    assert lock is not None and 0 < lock["time"] < 0.1
    for key in ("stopping_distance", "peak_deceleration", "peak_pitch_rate", "total_mass",
                "com_height", "com_to_front_contact"):
        assert isinstance(data["summary"][key], float)
    n = len(data["signals"]["time"])
    assert n > 100 and all(len(v) == n for v in data["signals"].values())
    assert (tmp_path / "run.png").stat().st_size > 10_000


def test_liftoff_json_has_deceleration_and_landing_peak_height(brake, tmp_path):
    # a short hard pulse, then no pressure until 1.5 s: the rear lifts and lands
    pulse = tmp_path / "pulse.csv"
    pulse.write_text("time [s],pressure [bar]\n0,0\n0.04,120\n0.09,120\n0.13,0\n1.5,0\n")
    out = brake("--speed", "20", "--pressure", str(pulse), "--grip", "good", "--format", "json")
    assert out.returncode == 0, out.stderr
    ev = json.loads(out.stdout)["events"]
    assert ev["rear_liftoff"]["deceleration"] > 0
    assert ev["rear_landing"] is not None and ev["rear_landing"]["peak_height"] > 0


def test_csv_and_table(brake, tmp_path):
    csv_in = tmp_path / "p.csv"
    csv_in.write_text("time [s],pressure [bar]\n0,0\n0.1,60\n0.4,60\n")
    out = brake("--speed", "15", "--pressure", str(csv_in), "--grip", "normal",
                "--rider", "female_p50", "--format", "csv")
    assert out.returncode == 0, out.stderr
    header = out.stdout.splitlines()[0]
    assert header.startswith("time [s],vehicle_speed [m/s],")
    table = brake("--speed", "15", "--pressure", str(csv_in), "--grip", "normal")
    assert table.returncode == 0 and "front_lockup" in table.stdout


@pytest.mark.parametrize("args, message", [
    (["--rider", "nobody"], "unknown rider"),
    (["--pressure", "trapezoid:100,-5,1"], "must not be negative, got -5 bar"),
    (["--pressure", "trapezoid:-700,100,0.5"], "must be positive, got -700 bar/s"),
    (["--pressure", "missing.csv"], "missing.csv: no such file"),
    (["--speed", "-3"], "--speed"),
    (["--grip", "ice"], "invalid choice"),
    (["--plot", "out.gif"], "--plot"),
])
def test_bad_input_exits_2_with_one_line(brake, tmp_path, args, message):
    base = {"--speed": "20", "--pressure": "trapezoid:700,80,0.5", "--grip": "good"}
    for key, value in zip(args[::2], args[1::2]):
        base[key] = value
    argv = [x for kv in base.items() for x in kv]
    out = brake(*argv)
    assert out.returncode == 2
    assert out.stdout == ""
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert not list(tmp_path.glob("*.gif"))


def test_unknown_csv_column_exits_2(brake, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time [s],force [N]\n0,0\n1,1\n")
    out = brake("--speed", "20", "--pressure", str(bad), "--grip", "good")
    assert out.returncode == 2 and "unknown column 'force'" in out.stderr


def test_runs_over_a_bump(brake):
    out = brake("--speed", "10", "--pressure", "trapezoid:1000,5,2", "--grip", "good",
                "--road", "bump:0.03,3,1.5", "--format", "csv")
    assert out.returncode == 0, out.stderr
    rows = [line.split(",") for line in out.stdout.splitlines()]
    col = rows[0].index("com_height [m]")
    heights = np.array([float(r[col]) for r in rows[1:]])
    # the combined centre of mass rides over the bump: up by about its height
    assert 0.5 * 0.03 < heights.max() - heights[0] < 1.5 * 0.03
