"""``bikemodels brake`` and the instruments: the readings as CSV columns,
``--sensors FILE`` (a TOML [sensors] table of SensorSpec's fields) and its
bad input (exit 2, one line on stderr, before any run)."""
import io

import numpy as np
import pandas as pd
import pytest

PRESSURE = "trapezoid:700,60,0.5"
READINGS = ["imu_fx [m/s^2]", "imu_fz [m/s^2]", "imu_pitch_rate [rad/s]",
            "front_wheel_pulses [-]", "rear_wheel_pulses [-]", "front_pulse_speed [m/s]",
            "rear_pulse_speed [m/s]", "front_pressure_sensor [Pa]", "rear_pressure_sensor [Pa]"]


@pytest.fixture
def brake(run_bikemodels, tmp_path, monkeypatch):
    """``bikemodels brake ARGS...`` run in tmp_path."""
    monkeypatch.chdir(tmp_path)
    return lambda *args: run_bikemodels("brake", *args)


def _csv(out):
    assert out.returncode == 0, out.stderr
    return pd.read_csv(io.StringIO(out.stdout))


def test_the_csv_ends_with_the_readings_and_the_settings_file_changes_only_them(brake, tmp_path):
    plain = _csv(brake("--speed", "20", "--pressure", PRESSURE, "--grip", "good",
                       "--format", "csv"))
    assert list(plain.columns[-len(READINGS):]) == READINGS
    settings = tmp_path / "sensors.toml"
    settings.write_text("[sensors]\nteeth = 72\npressure_range = [0.0, 50e5]\n"
                        "sample_rate = 100\naccel_noise = 0.3\nseed = 5\n")
    tuned = _csv(brake("--speed", "20", "--pressure", PRESSURE, "--grip", "good",
                       "--format", "csv", "--sensors", str(settings)))
    assert list(tuned.columns) == list(plain.columns)
    for column in plain.columns[:-len(READINGS)]:
        assert np.array_equal(plain[column], tuned[column], equal_nan=True), column
    # twice the teeth: twice the pulses, give or take one
    pulses = tuned["front_wheel_pulses [-]"].iloc[-1]
    assert abs(pulses - 2 * plain["front_wheel_pulses [-]"].iloc[-1]) <= 2 and pulses > 100
    # clipped at 50 bar (the input reaches 60): the top code of the default resolution
    top = tuned["front_pressure_sensor [Pa]"].max()
    assert 50e5 - 250e5 / 4096 < top <= 50e5
    assert not np.array_equal(plain["imu_fx [m/s^2]"], tuned["imu_fx [m/s^2]"])
    # the same file, the same noise
    again = _csv(brake("--speed", "20", "--pressure", PRESSURE, "--grip", "good",
                       "--format", "csv", "--sensors", str(settings)))
    assert np.array_equal(again["imu_fx [m/s^2]"], tuned["imu_fx [m/s^2]"])


@pytest.mark.parametrize("text, message", [
    ("[sensors]\nteeth = 0\n", "teeth"),
    ("[sensors]\nteeths = 36\n", "unknown setting"),
    ("[sensors]\npressure_range = [1e5]\n", "pressure_range"),
    ("[sensors]\nsample_rate = -1\n", "sample_rate"),
    ("teeth = 36\n", "expected a [sensors] table"),
    ("[sensors\n", "sensors.toml"),
])
def test_bad_sensor_settings_exit_2_with_one_line(brake, tmp_path, text, message):
    settings = tmp_path / "sensors.toml"
    settings.write_text(text)
    out = brake("--speed", "20", "--pressure", PRESSURE, "--grip", "good",
                "--sensors", str(settings))
    assert out.returncode == 2 and out.stdout == ""
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr


def test_a_missing_settings_file_exits_2(brake):
    out = brake("--speed", "20", "--pressure", PRESSURE, "--grip", "good",
                "--sensors", "nothere.toml")
    assert out.returncode == 2 and "nothere.toml" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
