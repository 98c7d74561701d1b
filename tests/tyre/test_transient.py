"""Transient longitudinal slip: relaxation, lock-up, standstill, fallback."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bikemodels.errors import ParameterError
from bikemodels.tyre import (MagicFormula, TransientSlip, kinematic_slip, load_bicycle_tyre,
                             read_tir, slip_velocity)
from tests.paths import TIR_DIR

R = 0.353  # wheel radius [m]
I_WHEEL = 0.16  # wheel spin inertia [kg m^2], Maier et al. 2017 Table 2


@pytest.fixture(scope="module")
def bicycle():
    return MagicFormula(load_bicycle_tyre())


def test_step_in_slip_relaxes_with_time_constant_sigma_over_vx(bicycle):
    # Constant Vx = 5 m/s, slip speed stepped to 0.25 m/s (kappa = -0.05) at t = 0:
    # kappa'(t) = -0.05 (1 - exp(-t |Vx| / sigma)) for the plain load-dependent model.
    model = TransientSlip(bicycle, slip_dependent=False)
    fz, vx, vsx = 800.0, 5.0, 0.25
    tau = float(bicycle.relaxation_length(fz)) / vx
    assert tau == pytest.approx(0.153907 * 0.353 * 800 / 500 / 5.0, rel=1e-12)  # PTX1 R0 Fz/Fz0
    t = np.linspace(0.0, 5 * tau, 11)
    sol = solve_ivp(lambda _, y: model.rate(y, vx, vsx, fz), (0.0, t[-1]), [0.0], t_eval=t,
                    rtol=1e-11, atol=1e-14)
    np.testing.assert_allclose(sol.y[0], -0.05 * (1 - np.exp(-t / tau)), atol=1e-9)


def test_small_step_relaxes_the_same_with_the_slip_dependent_length(bicycle):
    # In the linear range the secant ratio is 1: same time constant (to 1e-4).
    model = TransientSlip(bicycle)
    fz, vx = 500.0, 8.0
    tau = float(bicycle.relaxation_length(fz)) / vx
    rate = model.rate(-1e-5, vx, 0.0, fz)  # relaxing from -1e-5 towards 0
    assert rate == pytest.approx(1e-5 / tau, rel=1e-4)
    # ...and sliding shortens it: at kappa' = -1 sigma_eff = sigma Fx0(-1) / (-Kxk)
    sigma_lock = model.relaxation_length(-1.0, fz)
    assert sigma_lock == pytest.approx(
        float(bicycle.relaxation_length(fz) * bicycle.fx0(-1.0, fz) / -bicycle.slip_stiffness(fz)),
        rel=1e-12)
    assert sigma_lock < 0.05 * bicycle.relaxation_length(fz)


def test_wheel_braked_to_lock_reaches_minus_one_smoothly(bicycle):
    # Bicycle at a constant 5 m/s; the wheel's spin is ramped linearly to zero in 50 ms and
    # held there. kappa' must fall monotonically to -1, never past it, without jumps.
    model = TransientSlip(bicycle)
    vx, fz = 5.0, 600.0

    def omega(t):
        return vx / R * max(0.0, 1.0 - t / 0.05)

    t = np.linspace(0.0, 0.2, 2001)
    sol = solve_ivp(lambda s, y: model.rate(y, vx, slip_velocity(vx, omega(s), R), fz),
                    (0.0, 0.2), [0.0], t_eval=t, rtol=1e-8, atol=1e-11, max_step=5e-3)
    kappa = sol.y[0]
    assert np.all(np.diff(kappa) <= 1e-8)  # monotone (to the solver tolerance)
    assert kappa.min() >= -1.0 - 1e-8  # no overshoot
    assert kappa[-1] == pytest.approx(-1.0, abs=1e-6)
    assert np.max(np.abs(np.diff(kappa))) < 0.02  # no jump larger than 2 % per 0.1 ms
    assert np.isclose(kappa, -1.0, atol=1e-3).any()


def test_coupled_lock_up_with_wheel_dynamics(bicycle):
    # Wheel spin I w' = -Fx R - T(w): the braking force Fx < 0 spins the wheel up; the
    # brake torque (600 N m, above the 1000 N * 1.19 * R the tyre can transmit) uses the
    # paper's stick-slip smoothing T = T_max (2/pi) atan(w r_eff / v_char).
    model = TransientSlip(bicycle)
    vx, fz = 5.0, 1000.0

    def rhs(t, y):
        w, k = y
        vsx = vx - w * R
        fx = model.fx(k, vx, vsx, fz)
        torque = min(t / 0.05, 1.0) * 600.0 * (2 / np.pi) * np.arctan(w * 0.08 / 2.78e-3)
        return [(-fx * R - torque) / I_WHEEL, model.rate(k, vx, vsx, fz)]

    sol = solve_ivp(rhs, (0.0, 0.3), [vx / R, 0.0], method="LSODA", rtol=1e-7, atol=1e-10,
                    max_step=5e-3)
    w, kappa = sol.y
    assert w.min() > -1e-6  # the wheel stops, it does not spin backwards
    assert np.all(np.diff(kappa) <= 1e-7)
    assert kappa[-1] == pytest.approx(kinematic_slip(vx, vx - w[-1] * R, 1.0), abs=1e-6)
    assert kappa[-1] < -0.99


def test_bicycle_braked_to_standstill_stops_without_chatter(bicycle):
    # Point-mass bicycle (100 kg) on one tyre (Fz = 1000 N), wheel locked from 5.56 m/s.
    # It must stop, roll back by no more than the carcass spring can store
    # (2 u_peak, u_peak = peak force / Cx, Cx = Kxk / sigma), and not oscillate.
    model = TransientSlip(bicycle)
    m, fz = 100.0, 1000.0

    def rhs(t, y):
        x, vx, w, k = y
        vsx = vx - w * R
        fx = model.fx(k, vx, vsx, fz)
        torque = min(t / 0.05, 1.0) * 600.0 * (2 / np.pi) * np.arctan(w * 0.08 / 2.78e-3)
        return [vx, fx / m, (-fx * R - torque) / I_WHEEL, model.rate(k, vx, vsx, fz)]

    sol = solve_ivp(rhs, (0.0, 1.2), [0.0, 5.56, 5.56 / R, 0.0], method="LSODA", rtol=1e-6,
                    atol=1e-9, max_step=1e-2)
    x, vx, w, kappa = sol.y
    assert np.all(np.isfinite(sol.y))
    stop = np.argmax(vx < 1e-3)
    assert 0.5 < sol.t[stop] < 0.9  # mu between 0.76 (sliding) and 1.19 (peak)
    cx = float(bicycle.slip_stiffness(fz) / bicycle.relaxation_length(fz))
    u_peak = -float(bicycle.fx0(np.linspace(-1, 0, 1001), fz).min()) / cx
    assert x.max() - x[-1] < 2 * u_peak
    assert np.count_nonzero(np.diff(np.sign(vx[stop:]))) <= 1
    assert abs(vx[-1]) < 1e-4
    assert abs(model.fx(kappa[-1], vx[-1], vx[-1] - w[-1] * R, fz)) < 1.0  # no residual push


def test_standstill_has_no_division_by_zero(bicycle):
    model = TransientSlip(bicycle)
    kappa_t = np.array([-1.0, -0.2, 0.0, 0.3])
    for vx, vsx in ((0.0, 0.0), (0.0, -0.5), (1e-12, 1e-12), (-0.3, -0.3)):
        rate = model.rate(kappa_t, vx, vsx, 500.0)
        fx = model.fx(kappa_t, vx, vsx, 500.0)
        assert np.all(np.isfinite(rate)) and np.all(np.isfinite(fx))
    # stopped and locked: the state relaxes to zero slip, not to -1
    assert model.rate(-1.0, 0.0, 0.0, 500.0) > 0.0
    assert kinematic_slip(0.0, 0.0, 1.0) == 0.0
    assert kinematic_slip(10.0, 10.0, 1.0) == -1.0  # locked above v_low: exactly -1


def test_lifted_wheel(bicycle):
    model = TransientSlip(bicycle)
    assert model.fx(-0.5, 5.0, 2.0, 0.0) == 0.0
    assert model.relaxation_length(-0.5, 0.0) == model.sigma_min  # floored, finite
    assert np.isfinite(model.rate(-0.5, 5.0, 2.0, 0.0))


def test_zero_relaxation_length_falls_back_to_kinematic_slip():
    goodyear = MagicFormula(read_tir(TIR_DIR / "chrono_335_65R22_5_G275MSA_60psi.tir"))
    assert goodyear.relaxation_length(21674.0) == 0.0  # PTX1..3 = 0
    model = TransientSlip(goodyear)
    assert model.kinematic
    assert np.all(model.rate(np.array([0.0, -0.3]), 10.0, 2.0, 20000.0) == 0.0)
    assert model.effective_slip(123.0, 10.0, 2.0) == pytest.approx(-0.2)  # state ignored
    assert model.fx(0.0, 10.0, 2.0, 20000.0) == pytest.approx(goodyear.fx0(-0.2, 20000.0))


def test_low_speed_damping_only_below_v_low(bicycle):
    model = TransientSlip(bicycle, low_speed_damping=1.0)
    assert model.effective_slip(-0.3, 5.0, 1.0) == -0.3  # above v_low: untouched
    # at rest, slipping at 0.2 m/s: kappa' - c * 1 * Vsx / v_low
    assert model.effective_slip(-0.3, 0.0, 0.2) == pytest.approx(-0.3 - 0.2)


def test_bad_parameters(bicycle):
    with pytest.raises(ParameterError, match="'v_low'"):
        TransientSlip(bicycle, v_low=0.0)
    with pytest.raises(ParameterError, match="'sigma_min'"):
        TransientSlip(bicycle, sigma_min=-1.0)
    with pytest.raises(ParameterError, match="'vx'"):
        TransientSlip(bicycle).rate(0.0, np.nan, 0.0, 500.0)
