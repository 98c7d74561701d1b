"""braking.calibrate's trials: one model per thread given each trial's
parameters in place, the Jacobian's simulations on several threads, and the
zero-phase low-pass of the residuals.

Synthetic measurements as in test_calibrate.py: runs of the model itself at
known parameters, 0.3 s of braking at 500 Hz, with seeded noise.
"""
from unittest import mock

import numpy as np
import pytest

from bikemodels import braking
from bikemodels.braking.measurement import Measurement
from bikemodels.errors import ParameterError

SPEED = 18 / 3.6  # m/s at the start of braking
NOISE = {"vehicle_speed": 0.05, "front_wheel_speed": 0.05, "pitch_rate": 0.02,
         "fork_deflection": 5e-4}  # m/s, m/s, rad/s, m
IMU_NOISE = {"imu_fx": 0.08, "imu_fz": 0.08}  # m/s^2


@pytest.fixture(scope="module")
def shipped():
    return braking.assemble("test_rider", grip="good")


def _measurement(params, noise, seed):
    t = np.arange(151) * 0.002
    series = braking.PressureSeries(t, np.minimum(t * 400e5, 60e5))  # 400 bar/s to 60 bar
    result = braking.run(braking.BrakingModel(params),
                         braking.Manoeuvre(SPEED, series, sample_rate=500.0, rtol=1e-7,
                                           atol=1e-9, stop_at_nose_over=False,
                                           free_roll=0.002))
    at = result.signals["time"].to_numpy()
    rng = np.random.default_rng(seed)
    return Measurement(t, series, {n: np.interp(t, at, result.signals[n].to_numpy())
                                   + rng.normal(0.0, s, t.size) for n, s in noise.items()})


# -- a model given new parameters in place ---------------------------------

def test_a_stiffer_fork_starts_from_its_own_equilibrium(shipped):
    model = braking.BrakingModel(shipped)
    before = model.static_equilibrium()
    stiffer = shipped.with_values(k_fork=1.2 * shipped.values["k_fork"])
    model.set_parameters(stiffer)
    fresh = braking.BrakingModel(stiffer).static_equilibrium()
    after = model.static_equilibrium()
    assert after.fork_sag < before.fork_sag - 1e-3  # a stiffer spring sags less
    assert np.array_equal(after.q, fresh.q)
    assert after.wheel_loads == fresh.wheel_loads


def test_a_damper_keeps_the_equilibrium_without_solving_it_again(shipped, monkeypatch):
    # damping acts through speeds, zero at standstill: the solve would
    # repeat itself bit for bit, so it is not run
    model = braking.BrakingModel(shipped)
    q = model.static_equilibrium().q
    softer = shipped.with_values(c_fork=0.5 * shipped.values["c_fork"], mu_pad=0.40)
    monkeypatch.setattr(braking.BrakingModel, "_solve_static",
                        lambda self, *a, **k: pytest.fail("solved again"))
    model.set_parameters(softer)
    assert np.array_equal(model.static_equilibrium().q, q)
    assert np.array_equal(model.p, braking.BrakingModel(softer).p)
    monkeypatch.undo()
    assert np.array_equal(braking.BrakingModel(softer).static_equilibrium().q, q)


# -- the Jacobian's simulations on threads ---------------------------------

@pytest.fixture(scope="module")
def fork_fit(shipped):
    """The fit of mu_pad and k_fork, serial and on two threads (started
    near the truth: a short fit, every trial of k_fork a new equilibrium),
    with the static equilibria each solved."""
    m = _measurement(shipped.with_values(mu_pad=0.40, k_fork=30000.0), NOISE, seed=3)
    start = shipped.with_values(mu_pad=0.41, k_fork=29000.0)
    fits, solve = {}, braking.BrakingModel._solve_static
    for workers in (1, 2):
        solved = []

        def counted(model, *args, **kwargs):
            solved.append(model)
            return solve(model, *args, **kwargs)

        with mock.patch.object(braking.BrakingModel, "_solve_static", counted):
            cal = braking.calibrate(start, m, ["mu_pad", "k_fork"], speed=SPEED,
                                    workers=workers)
        fits[workers] = cal, len(solved)
    return fits


def test_two_workers_fit_what_one_fits(fork_fit):
    serial, threads = fork_fit[1][0], fork_fit[2][0]
    assert serial.simulations == threads.simulations
    for name in ("mu_pad", "k_fork"):
        assert threads.estimates[name] == pytest.approx(serial.estimates[name], rel=1e-10)
        assert threads.standard_errors[name] == pytest.approx(serial.standard_errors[name],
                                                              rel=1e-8)
    assert abs(serial.estimates["k_fork"] - 30000.0) < 2 * serial.standard_errors["k_fork"]


def test_the_fitted_run_starts_from_the_fitted_parameters_equilibrium(fork_fit):
    # the model that ran the optimum saw other trials' k_fork first
    cal = fork_fit[2][0]
    fresh = braking.BrakingModel(cal.parameters).static_equilibrium()
    assert np.array_equal(cal.result.equilibrium.q, fresh.q)
    assert cal.parameters.values["k_fork"] == cal.estimates["k_fork"]


def test_a_mu_pad_column_keeps_the_trial_points_equilibrium_on_any_thread(fork_fit):
    # each Jacobian's mu_pad column leaves the equilibrium as it was: solved
    # at most once per trial point and k_fork column, serially and on the
    # threads (whose models take the trial point's from the calling thread's)
    (serial, serial_solves), thread_solves = fork_fit[1], fork_fit[2][1]
    assert serial_solves < serial.simulations
    assert thread_solves <= serial_solves


@pytest.mark.parametrize("workers", [0, -1, 1.5, True])
def test_bad_workers(shipped, workers):
    m = _measurement(shipped, {"vehicle_speed": 0.05}, seed=0)
    with pytest.raises(ParameterError, match="parameter 'workers'"):
        braking.calibrate(shipped, m, ["mu_pad"], speed=SPEED, workers=workers)


# -- the low-pass ------------------------------------------------------------

def test_the_specific_force_alone_gives_the_pad_friction_when_low_passed(shipped):
    # Unfiltered, this fit from the shipped 0.45 stops at 0.4496 (a far
    # minimum: the specific force rings with the wheel-spin and tyre-slip
    # modes near lock-up, which a small change of mu_pad shifts in phase).
    # Both signals through the same 20 Hz zero-phase low-pass: the fit
    # follows what the braking does, not the ringing.
    m = _measurement(shipped.with_values(mu_pad=0.40), IMU_NOISE, seed=7)
    cal = braking.calibrate(shipped, m, ["mu_pad"], speed=SPEED, filter_cutoff=20.0)
    se = cal.standard_errors["mu_pad"]
    assert 0 < se < 0.01 * 0.40
    assert abs(cal.estimates["mu_pad"] - 0.40) < 2 * se, (cal.estimates, se)
    assert 0.3 < cal.reduced_chi_square < 3  # the filtered noise counted as such
    for name, sigma in IMU_NOISE.items():  # unfiltered residual: the noise
        assert cal.residual_rms[name] == pytest.approx(sigma, rel=0.25)


@pytest.mark.parametrize("cutoff", [0.0, -5.0, 250.0, 1e4, float("nan"), "20"])
def test_bad_filter_cutoff(shipped, cutoff):
    m = _measurement(shipped, {"vehicle_speed": 0.05}, seed=0)
    with pytest.raises(ParameterError, match=r"parameter 'filter_cutoff'.*500 Hz"
                       if isinstance(cutoff, float) and cutoff == cutoff else
                       "parameter 'filter_cutoff'"):
        braking.calibrate(shipped, m, ["mu_pad"], speed=SPEED, filter_cutoff=cutoff)
