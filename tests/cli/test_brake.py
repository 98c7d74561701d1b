"""``bikemodels brake``: output layouts and exit codes (run away from the checkout)."""
import json
import subprocess
import sys

import pytest


def _brake(tmp_path, env, *args):
    return subprocess.run([sys.executable, "-m", "bikemodels", "brake", *args], cwd=tmp_path,
                          capture_output=True, text=True, env=env)


def test_json_layout(tmp_path, subprocess_env):
    out = _brake(tmp_path, subprocess_env, "--speed", "20", "--pressure",
                 "trapezoid:1500,100,0.3", "--grip", "worst", "--format", "json",
                 "--plot", "run.png")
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


def test_liftoff_json_has_deceleration_and_landing_peak_height(tmp_path, subprocess_env):
    # a short hard pulse, then no pressure until 1.5 s: the rear lifts and lands
    pulse = tmp_path / "pulse.csv"
    pulse.write_text("time [s],pressure [bar]\n0,0\n0.04,120\n0.09,120\n0.13,0\n1.5,0\n")
    out = _brake(tmp_path, subprocess_env, "--speed", "20", "--pressure", str(pulse),
                 "--grip", "good", "--format", "json")
    assert out.returncode == 0, out.stderr
    ev = json.loads(out.stdout)["events"]
    assert ev["rear_liftoff"]["deceleration"] > 0
    assert ev["rear_landing"] is not None and ev["rear_landing"]["peak_height"] > 0


def test_csv_and_table(tmp_path, subprocess_env):
    csv_in = tmp_path / "p.csv"
    csv_in.write_text("time [s],pressure [bar]\n0,0\n0.1,60\n0.4,60\n")
    out = _brake(tmp_path, subprocess_env, "--speed", "15", "--pressure", str(csv_in),
                 "--grip", "normal", "--rider", "female_p50", "--format", "csv")
    assert out.returncode == 0, out.stderr
    header = out.stdout.splitlines()[0]
    assert header.startswith("time [s],vehicle_speed [m/s],")
    table = _brake(tmp_path, subprocess_env, "--speed", "15", "--pressure", str(csv_in),
                   "--grip", "normal")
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
def test_bad_input_exits_2_with_one_line(tmp_path, subprocess_env, args, message):
    base = {"--speed": "20", "--pressure": "trapezoid:700,80,0.5", "--grip": "good"}
    for key, value in zip(args[::2], args[1::2]):
        base[key] = value
    argv = [x for kv in base.items() for x in kv]
    out = _brake(tmp_path, subprocess_env, *argv)
    assert out.returncode == 2
    assert out.stdout == ""
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert not list(tmp_path.glob("*.gif"))


def test_unknown_csv_column_exits_2(tmp_path, subprocess_env):
    bad = tmp_path / "bad.csv"
    bad.write_text("time [s],force [N]\n0,0\n1,1\n")
    out = _brake(tmp_path, subprocess_env, "--speed", "20", "--pressure", str(bad),
                 "--grip", "good")
    assert out.returncode == 2 and "unknown column 'force'" in out.stderr
