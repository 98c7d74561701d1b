"""braking.calibrate: known parameters recovered from a synthetic measurement.

The measurement is a run of the model itself at known parameters (mu_pad
0.40, c_fork 3000 N s/m against the shipped 0.45 and 4000 the fit starts
from), 0.3 s of braking sampled at 500 Hz, with seeded white noise or none;
short runs keep the fits to seconds.
"""
import numpy as np
import pytest

from bikemodels import braking
from bikemodels.braking.calibration import CalibrationWarning, noise_estimate
from bikemodels.braking.measurement import Measurement, read_measurement_csv
from bikemodels.errors import FileFormatError, ParameterError

TRUE = {"mu_pad": 0.40, "c_fork": 3000.0}
SPEED = 18 / 3.6  # m/s at the start of braking
NOISE = {"vehicle_speed": 0.05, "front_wheel_speed": 0.05, "pitch_rate": 0.02,
         "fork_deflection": 5e-4}  # m/s, m/s, rad/s, m


@pytest.fixture(scope="module")
def shipped():
    return braking.assemble("test_rider", grip="good")


@pytest.fixture(scope="module")
def truth(shipped):
    """(pressure series, noise-free signals at its times) of the known parameters."""
    t = np.arange(151) * 0.002
    series = braking.PressureSeries(t, np.minimum(t * 400e5, 60e5))  # 400 bar/s to 60 bar
    model = braking.BrakingModel(shipped.with_values(**TRUE))
    result = braking.run(model, braking.Manoeuvre(SPEED, series, sample_rate=500.0, rtol=1e-7,
                                                  atol=1e-9, stop_at_nose_over=False,
                                                  free_roll=0.002))
    at = result.signals["time"].to_numpy()
    return series, {name: np.interp(t, at, result.signals[name].to_numpy()) for name in NOISE}


@pytest.fixture(scope="module")
def noise_free_fit(shipped, truth):
    series, signals = truth
    return braking.calibrate(shipped, Measurement(series.time, series, signals),
                             ["mu_pad", "c_fork"], speed=SPEED)


def test_noise_free_run_recovers_the_parameters_to_1e_6(noise_free_fit):
    cal = noise_free_fit
    for name, value in TRUE.items():
        assert abs(cal.estimates[name] / value - 1) < 1e-6, (name, cal.estimates[name])
    assert cal.unidentifiable == {}


def test_noisy_run_recovers_the_parameters_within_two_standard_errors(shipped, truth):
    series, signals = truth
    rng = np.random.default_rng(18)
    noisy = {name: values + rng.normal(0.0, NOISE[name], values.size)
             for name, values in signals.items()}
    cal = braking.calibrate(shipped, Measurement(series.time, series, noisy),
                            ["mu_pad", "c_fork"], speed=SPEED)
    for name, value in TRUE.items():
        se = cal.standard_errors[name]
        assert 0 < se < 0.05 * value, (name, se)  # the data do pin it down
        assert abs(cal.estimates[name] - value) < 2 * se, (name, cal.estimates)
    for name, sigma in NOISE.items():  # the noise estimated from the data
        assert cal.sigma[name] == pytest.approx(sigma, rel=0.2)
        assert cal.residual_rms[name] == pytest.approx(sigma, rel=0.2)
    c = cal.correlation
    assert np.allclose(c, c.T) and np.allclose(np.diag(c), 1.0)
    assert cal.unidentifiable == {}


def test_a_parameter_without_effect_is_flagged(shipped, truth):
    series, signals = truth  # the rear brake never brakes: its radius does nothing
    with pytest.warns(CalibrationWarning, match="r_brake_R cannot be identified"):
        cal = braking.calibrate(shipped, Measurement(series.time, series, signals),
                                ["r_brake_R"], speed=SPEED)
    assert "noise" in cal.unidentifiable["r_brake_R"]


def test_noise_estimate_of_a_smooth_signal_with_white_noise():
    t = np.linspace(0, 1, 1001)
    values = 3 * np.sin(2 * np.pi * t) + np.random.default_rng(1).normal(0, 0.01, t.size)
    assert noise_estimate(values) == pytest.approx(0.01, rel=0.1)


# -- bad input: one error naming what was wrong, before any simulation -----

def _csv(tmp_path, text):
    path = tmp_path / "run.csv"
    path.write_text(text)
    return path


GOOD = "time [s],pressure [bar],vehicle speed [km/h]\n0,0,18\n0.002,1,17.9\n0.004,2,17.8\n"


def test_measurement_csv_units_are_converted(tmp_path):
    m = read_measurement_csv(_csv(tmp_path, "time [ms],pressure [bar],pitch rate [deg/s],"
                                            "fork travel [mm]\n0,0,0,10\n2,1,180,20\n"))
    assert m.time.tolist() == [0.0, 0.002]
    assert m.pressure.front.tolist() == [0.0, 1e5]
    assert m.signals["pitch_rate"] == pytest.approx([0.0, np.pi])
    assert m.signals["fork_deflection"] == pytest.approx([0.01, 0.02])


@pytest.mark.parametrize("text, message", [
    ("time [s],vehicle speed [km/h]\n0,18\n1,17\n", r"run.csv:1: missing column pressure \[bar\]"),
    ("time [s],pressure [bar]\n0,0\n1,1\n", "no measured signal"),
    ("time [s],pressure [bar],vehicle speed [mph]\n0,0,18\n1,1,17\n",
     r"run.csv:1: unknown vehicle speed unit \[mph\]"),
    ("time [s],pressure [bar],vehicle speed [km/h]\n0,0,18\n0.2,1,17\n0.1,2,16\n",
     "run.csv:4: time is not strictly increasing"),
    ("time [s],pressure [bar],vehicle speed [km/h]\n0,0,18\n0.2,1,nan\n",
     "run.csv:3: not finite: 'nan'"),
    ("time [s],pressure [bar],acceleration [m/s]\n0,0,1\n1,1,1\n",
     "give the IMU's specific force in frame axes as 'imu fx"),
    ("time [s],pressure [bar],imu fx [m/s]\n0,0,1\n1,1,1\n",
     r"run.csv:1: unknown imu fx unit \[m/s\]"),
])
def test_bad_measurement_csv(tmp_path, text, message):
    with pytest.raises(FileFormatError, match=message):
        read_measurement_csv(_csv(tmp_path, text))


@pytest.mark.parametrize("names, kwargs, message", [
    (["bogus"], {}, "parameter 'bogus': no such model parameter"),
    (["rest_hip"], {}, "follows from the rider's posture"),
    (["L0_arm"], {}, "follows from the rider's posture"),
    (["mu_pad", "mu_pad"], {}, "named twice"),
    (["LMUX"], {}, "has no default bounds"),
    (["c_fork"], {"bounds": {"c_fork": (-1.0, 5000.0)}}, "outside its limits"),
    (["c_fork"], {"bounds": {"k_fork": (1e4, 3e4)}}, "not fitted"),
    (["c_fork"], {"sigma": {"pitch_rate": 0.1}}, "not a measured signal"),
])
def test_bad_calibration_request(tmp_path, shipped, names, kwargs, message):
    with pytest.raises(ParameterError, match=message):
        braking.calibrate(shipped, _csv(tmp_path, GOOD), names, **kwargs)


def test_parameters_entering_only_as_a_product_are_flagged_as_correlated(shipped, truth):
    # the brake torque is 2 mu_pad p A_piston r (...): only the product is seen
    series, signals = truth
    at_truth = shipped.with_values(**TRUE)
    with pytest.warns(CalibrationWarning, match="correlated above 0.95"):
        cal = braking.calibrate(at_truth, Measurement(series.time, series, signals),
                                ["mu_pad", "A_piston"], speed=SPEED)
    assert set(cal.unidentifiable) == {"mu_pad", "A_piston"}
    assert abs(cal.correlation[0, 1]) > 0.95


def test_the_given_speed_is_the_speed_at_the_start_of_braking(noise_free_fit):
    """A measurement's time 0 is the start of braking and ``speed`` the speed
    there: the fitted run brakes from it (a free roll before the braking
    would lose ~0.2 % of it to rolling resistance and bias mu_pad)."""
    run = noise_free_fit.result.signals
    at_braking = float(np.interp(0.0, run["time"], run["vehicle_speed"]))
    # one sample (2 ms) of rolling before the braking: 2e-5; a 0.2 s free roll 1.7e-3
    assert at_braking == pytest.approx(SPEED, rel=1e-4)
