"""braking.calibrate against the instruments' channels and the rider's posture.

Synthetic measurements, as in test_calibrate.py: runs of the model itself at
known parameters, 0.3 s of braking at 500 Hz. Here the measured signals are
the instruments' readings (bikemodels.braking.sensors: the IMU's specific
force and gyro, the speeds derived from the pulse wheels), read from a CSV
with the sensors' column names; and a posture parameter (the handlebar
height), whose fit solves the rider's posture again at every trial.
"""
import numpy as np
import pytest

from bikemodels import braking
from bikemodels.braking.measurement import Measurement, read_measurement_csv

SPEED = 18 / 3.6
IMU_NOISE = {"imu_fx": 0.08, "imu_fz": 0.08, "imu_pitch_rate": 0.01}  # m/s^2, rad/s


@pytest.fixture(scope="module")
def shipped():
    return braking.assemble("test_rider", grip="good")


def _run(params, names):
    t = np.arange(151) * 0.002
    series = braking.PressureSeries(t, np.minimum(t * 400e5, 60e5))
    result = braking.run(braking.BrakingModel(params),
                         braking.Manoeuvre(SPEED, series, sample_rate=500.0, rtol=1e-7,
                                           atol=1e-9, stop_at_nose_over=False,
                                           free_roll=0.002))
    at = result.signals["time"].to_numpy()
    return series, {n: np.interp(t, at, result.signals[n].to_numpy()) for n in names}


def test_imu_and_pulse_columns_are_read_with_their_units(tmp_path):
    path = tmp_path / "run.csv"
    path.write_text("time [ms],pressure [bar],imu fx [g],imu_fz [m/s^2],imu pitch rate [deg/s],"
                    "front pulse speed [km/h],rear pulse speed [m/s]\n"
                    "0,0,-0.5,9.81,90,36,5\n2,1,-0.6,9.7,180,36,5\n")
    m = read_measurement_csv(path)
    assert m.signals["imu_fx"] == pytest.approx([-0.5 * 9.80665, -0.6 * 9.80665])
    assert m.signals["imu_fz"] == pytest.approx([9.81, 9.7])
    assert m.signals["imu_pitch_rate"] == pytest.approx([np.pi / 2, np.pi])
    assert m.signals["front_pulse_speed"] == pytest.approx([10.0, 10.0])
    assert m.signals["rear_pulse_speed"] == pytest.approx([5.0, 5.0])


def _csv(path, series, signals):
    """A measurement CSV with the sensors' own column names and units."""
    columns = ["time [s]", "pressure [Pa]"] + [f"{n} [{'rad/s' if 'rate' in n else 'm/s^2'}]"
                                              for n in signals]
    rows = np.column_stack([series.time, series.front] + list(signals.values()))
    path.write_text(",".join(columns) + "\n"
                    + "\n".join(",".join(repr(float(x)) for x in row) for row in rows) + "\n")
    return path


def test_the_imu_columns_are_the_plants_readings(shipped, tmp_path):
    # a measurement of the readings at known parameters, through the CSV
    # reader: the fit started there stays there, every channel matched to
    # the integrator's noise (a channel read under the wrong name, unit or
    # sign, or compared with another reading, is off by m/s^2)
    true = {"mu_pad": 0.40, "c_fork": 3000.0}
    series, signals = _run(shipped.with_values(**true), IMU_NOISE)
    path = _csv(tmp_path / "imu.csv", series, signals)
    cal = braking.calibrate(shipped.with_values(**true), path, ["mu_pad"], speed=SPEED,
                            sigma=IMU_NOISE)
    assert cal.estimates["mu_pad"] == pytest.approx(0.40, rel=1e-6)
    for name in IMU_NOISE:
        assert cal.residual_rms[name] < 1e-6 * max(np.abs(signals[name]).max(), 1.0), name
    assert np.abs(signals["imu_fz"]).max() > 5.0  # the reading carries gravity


@pytest.mark.slow  # a fit: tens of simulations
def test_pad_friction_from_the_gyro(shipped, tmp_path):
    # the IMU's pitch rate with seeded noise: mu_pad (0.40, the fit starts
    # from the shipped 0.45) back within two standard errors. (The specific
    # force rings with the wheel-spin and tyre-slip modes near lock-up: a
    # fit on it alone is rough, tried from 0.45 it stops at a far minimum;
    # low-passed it is not: test_calibrate_workers.py.)
    true = {"mu_pad": 0.40}
    series, signals = _run(shipped.with_values(**true), ["imu_pitch_rate"])
    rng = np.random.default_rng(7)
    noisy = {n: v + rng.normal(0.0, IMU_NOISE[n], v.size) for n, v in signals.items()}
    cal = braking.calibrate(shipped, _csv(tmp_path / "gyro.csv", series, noisy), list(true),
                            speed=SPEED)
    se = cal.standard_errors["mu_pad"]
    assert 0 < se < 0.05 * 0.40
    assert abs(cal.estimates["mu_pad"] - 0.40) < 2 * se, (cal.estimates, se)
    assert cal.residual_rms["imu_pitch_rate"] == pytest.approx(0.01, rel=0.25)


@pytest.mark.slow  # a fit, the posture and equilibrium solved at every trial
def test_the_handlebar_height_with_the_posture_solved_again(shipped):
    # 3 cm higher grip: a more upright rider, the weight further back
    true = shipped.with_posture_values(H_z=shipped.values["H_z"] + 0.03)
    assert true.values["rest_spine"] != shipped.values["rest_spine"]  # the springs follow
    series, signals = _run(true, ["fork_deflection", "pitch_rate", "vehicle_speed"])
    cal = braking.calibrate(shipped, Measurement(series.time, series, signals), ["H_z"],
                            bounds={"H_z": (shipped.values["H_z"] - 0.1,
                                            shipped.values["H_z"] + 0.1)}, speed=SPEED)
    assert cal.estimates["H_z"] == pytest.approx(true.values["H_z"], abs=1e-5)
    assert cal.parameters.values["rest_spine"] == pytest.approx(true.values["rest_spine"],
                                                                abs=1e-4)
