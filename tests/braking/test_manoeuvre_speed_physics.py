"""What the speed work on the braking run changed, checked by physics:

- the free roll starts in steady rolling (BrakingModel.steady_rolling), not
  in the no-slip state: the slips balance the rolling resistance, the bike
  decelerates as a whole (Newton), each wheel's moments balance its spin-down;
- CVODE restarts at the breakpoints of the input table: the run agrees with
  scipy's Radau where carrying the history across the kink did not;
- the native accelerations (null-space products block by block) equal a
  dense KKT solve of the same M, F, A;
- the static equilibrium is solved once per parameter vector, and the
  Levenberg-Marquardt first try finds the trust region's root.
"""
import math

import numpy as np
import pytest

from bikemodels.braking import BrakingModel, Manoeuvre, run, trapezoid
from bikemodels.whipple.model import Whipple

KMH = 1 / 3.6
BAR = 1e5


@pytest.fixture(scope="module")
def good():
    model = BrakingModel.for_rider("test_rider", grip="good")
    eq = model.static_equilibrium()
    y, q, u = model.steady_rolling(eq.q, 20 * KMH)
    return model, eq, y, q, u


def test_steady_rolling_is_steady(good):
    model, _, y, q, u = good
    ydot, _, _, _ = model.native.state_derivative(y, model.p, np.zeros(3), q)
    names = model.state_names
    body = [k for k, name in enumerate(names)
            if name.startswith("u_") and name not in ("u_x", "u_theta_R", "u_theta_F")]
    # body at rest relative to the road: measured |u'| 2e-11 (from 0.1-0.4 in
    # the no-slip state: the slip forces pitch the body); slips steady: 1e-14
    assert np.max(np.abs(ydot[body])) < 1e-9
    assert np.max(np.abs(ydot[-model.n_x:])) < 1e-9
    # the bike decelerates as a whole: sum of tyre Fx = m u_x' (momentum)
    x = y[-model.n_x:]
    tyres = model.native.evaluate("tyres", q=q, u=u, x=x, p=model.p).reshape(2, 7)
    a = ydot[names.index("u_x")]
    assert tyres[:, 1].sum() == pytest.approx(model.total_mass * a, rel=1e-6)
    # braking by rolling resistance alone: QSY1 (Fz_R + Fz_F) R0 / (hub height) over
    # the mass, wheel spin inertia aside (measured 0.0583 m/s^2 against 0.0594)
    v = model.parameters.values
    drag = (v["QSY1_R"] * tyres[0, 0] + v["QSY1_F"] * tyres[1, 0]) * v["R0"] / (
        v["R0"] - tyres[:, 3].mean())
    assert -a == pytest.approx(drag / model.total_mass, rel=0.1)
    # each transient slip is the kinematic one, and each wheel turns down
    # with the bike: omega' r_eff = u_x' (slip speed constant)
    assert tyres[:, 6] == pytest.approx(tyres[:, 2], abs=1e-12)
    e = v["e_contact"]
    for wheel, row in (("theta_R", 0), ("theta_F", 1)):
        r_eff = v["R0"] - (tyres[row, 3] + math.sqrt(tyres[row, 3] ** 2 + e * e)) / 2
        spin_rate = ydot[names.index("u_" + wheel)] + ydot[names.index("u_pitch")]
        assert spin_rate * r_eff == pytest.approx(a, rel=1e-6)


def test_steady_rolling_against_the_no_slip_state(good):
    model, eq, y, q, u = good
    q0, u0 = model.rolling_state(eq.q, 20 * KMH)
    # the slips carry the rolling resistance: Fx = -My / r per tyre, so
    # kappa' = -QSY1 R0 / (r PKX1) within the wheel-inertia share
    v = model.parameters.values
    slips = y[-model.n_x:]
    expected = [-v[f"QSY1_{w}"] / (v[f"PKX1_{w}"] * v[f"LKX_{w}"]) for w in ("R", "F")]
    # measured -2.75e-4 and -2.71e-4 against -2.76e-4
    assert slips == pytest.approx(expected, rel=0.05)
    # the wheels turn a little slower than rolling without slip
    i = model.index
    assert u[i("theta_R")] < u0[i("theta_R")] and u[i("theta_F")] < u0[i("theta_F")]
    assert u[i("x")] == 20 * KMH


def test_free_roll_from_steady_rolling_stays_quiet(good):
    model, *_ = good
    res = run(model, Manoeuvre(20 * KMH, trapezoid(700 * BAR, 100 * BAR, 0.05), free_roll=0.1))
    roll = res.signals[res.signals.time < 0]
    # no start transient: front slip and pitch rate flat (measured: slip spread
    # 2.4e-8, pitch rate 1e-7 rad/s, the integrator's tolerance; from the
    # no-slip state the slip rings through 1.2e-3 and the pitch rate 3.3e-3 rad/s)
    assert np.ptp(roll.front_brake_slip) < 1e-6
    assert np.max(np.abs(roll.pitch_rate)) < 1e-5


def test_cvode_restarts_at_the_input_kinks_and_agrees_with_radau():
    # 25 km/h, worst grip, panic braking from steady rolling: carrying the BDF
    # history across the start of braking took a 10 ms step to a wrong
    # solution (lock-up at 53 ms with the bike off the road); measured now
    # 60.452 ms from both integrators
    model = BrakingModel.for_rider("test_rider", grip="worst")
    man = Manoeuvre(25 * KMH, trapezoid(700 * BAR, 100 * BAR, 0.1), free_roll=0.1)
    cvode = run(model, man)
    radau = run(model, man, method="Radau")
    assert cvode.events["front_lockup"]["time"] == pytest.approx(
        radau.events["front_lockup"]["time"], abs=1e-5)
    assert cvode.signals.front_load.max() == pytest.approx(radau.signals.front_load.max(),
                                                           rel=1e-3)


def _kkt(native, p, q, u, x, r, n, m):
    out = native.evaluate("eom", q=q, u=u, x=x, r=r, p=p)
    M, F, bias = out[:n * n].reshape(n, n), out[n * n:n * n + n], out[n * n + n:n * n + n + m]
    A = native.evaluate("constraints", q=q, u=u, p=p)[:m * n].reshape(m, n)
    K = np.block([[M, -A.T], [A, np.zeros((m, m))]])
    sol = np.linalg.solve(K, np.concatenate([F, -bias]))
    return sol[:n], sol[n:]


def test_native_accelerations_equal_a_kkt_solve(good):
    model, _, y, q, _ = good
    rng = np.random.default_rng(8)
    nat, n, m = model.native, model.n, model.native.n_constraints
    for _ in range(5):
        yy = y + rng.normal(0, 0.05, y.size) * (np.abs(y) + 0.1)
        r = np.array([rng.uniform(0, 80e5), rng.uniform(0, 20e5), rng.uniform(-20, 20)])
        _, qq, uu, _ = nat.state_derivative(yy, model.p, r, q)
        xx = yy[-model.n_x:]
        udot, lam = nat.accelerations(qq, uu, model.p, r, xx)
        ref_udot, ref_lam = _kkt(nat, model.p, qq, uu, xx, r, n, m)
        assert np.max(np.abs(udot - ref_udot)) < 1e-11 * max(1.0, np.max(np.abs(ref_udot)))
        assert np.max(np.abs(lam - ref_lam)) < 1e-11 * max(1.0, np.max(np.abs(ref_lam)))


def test_whipple_accelerations_equal_a_kkt_solve():
    bike = Whipple()
    nat = bike.native
    q, u = bike.upright_state(4.0, roll=0.1, steer=0.05)
    rng = np.random.default_rng(3)
    n, m = nat.n, nat.n_constraints
    for _ in range(3):
        ui = u.copy()
        ui[nat.independent_speeds] += rng.normal(0, 0.3, len(nat.independent_speeds))
        ui = nat.dependent_speeds(q, ui, bike.p)
        r = rng.normal(0, 1, 3)
        udot, lam = nat.accelerations(q, ui, bike.p, r)
        ref_udot, ref_lam = _kkt(nat, bike.p, q, ui, None, r, n, m)
        assert np.max(np.abs(udot - ref_udot)) < 1e-11 * max(1.0, np.max(np.abs(ref_udot)))
        assert np.max(np.abs(lam - ref_lam)) < 1e-11 * max(1.0, np.max(np.abs(ref_lam)))


def test_equilibrium_is_solved_again_for_changed_parameters():
    model = BrakingModel.for_rider("test_rider", grip="good")
    sag = model.static_equilibrium().fork_sag
    k = model.parameter_names.index("k_fork")
    stiff = model.p[k]
    model.p[k] = 2 * stiff  # in place: the kept equilibrium must not be reused
    stiffer = model.static_equilibrium()
    assert stiffer.fork_sag < 0.8 * sag
    assert stiffer.closure_residual < 1e-10
    model.p[k] = stiff
    assert model.static_equilibrium().fork_sag == sag
    # and a copy is handed out: changing it leaves the kept one alone
    eq = model.static_equilibrium()
    eq.q[:] = 0.0
    assert model.static_equilibrium().fork_sag == sag


@pytest.mark.parametrize("rider", ["test_rider", "female_p5", "male_p95"])
def test_levenberg_marquardt_finds_the_trust_region_root(rider):
    model = BrakingModel.for_rider(rider, grip="good")
    fast = model.static_equilibrium()
    slow_q = model._solve_static(levenberg_marquardt_first=False)  # the trust region alone
    slow = model._equilibrium(slow_q, np.zeros(model.n))
    assert np.max(np.abs(fast.q - slow.q)) < 1e-11  # measured 3e-13
    assert fast.wheel_loads == pytest.approx(slow.wheel_loads, rel=1e-12)
