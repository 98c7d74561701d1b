"""Braking model at rest: static equilibrium, loads, sag, closures, riders."""
import math

import numpy as np
import pytest

from bikemodels.braking import BrakingModel, rider_names
from tests.oracles.published_braking import number

G = 9.81


@pytest.fixture(scope="module")
def test_rider():
    model = BrakingModel.for_rider("test_rider")
    return model, model.static_equilibrium()


def test_static_loads_sum_to_weight_and_split_as_the_com_says(test_rider):
    model, eq = test_rider
    rear, front = eq.wheel_loads
    assert rear + front == pytest.approx(eq.total_mass * G, rel=1e-9)
    # moments about the rear contact: N_f L = m g b (contacts below the hubs)
    assert front * eq.wheelbase == pytest.approx(eq.total_mass * G * eq.com_to_rear_contact,
                                                 rel=1e-8)
    assert eq.wheelbase == pytest.approx(1.10, abs=0.01)  # Table 2: F - A = 1.10 m, sag moves it


def test_fork_sag_and_tyre_deflections_match_the_stiffnesses(test_rider):
    model, eq = test_rider
    v = model.parameters.values
    rear, front = eq.wheel_loads
    # tyre: Fz = k pos(delta), pos(d) = (d + sqrt(d^2 + e^2)) / 2 the smooth
    # lift-off law (e = 0.1 mm): delta = s - e^2 / (4 s) with s = Fz / k; the
    # smoothing shifts delta by e^2 / (4 delta) = 0.6 um (1.5e-4) here
    e = v["e_contact"]
    for load, deflection in zip(eq.wheel_loads, eq.tyre_deflections):
        s = load / v["k_tyre"]
        assert deflection == pytest.approx(s - e * e / (4 * s), rel=1e-6)
        assert deflection == pytest.approx(s, rel=5e-4)
    # fork: the spring carries the axial part of the front load less the
    # weight below it (dip tube + front wheel); the top-out stop's smooth tail
    # adds ~0.3 N (< 1e-3 relative)
    axis = np.array([v["D_x"] - v["C_x"], v["D_z"] - v["C_z"]])
    axis /= np.linalg.norm(axis)
    pitch = eq.q[model.index("pitch")]
    axis_z = -math.sin(pitch) * axis[0] + math.cos(pitch) * axis[1]
    below = (v["m_dip"] + v["m_wheel_F"]) * G
    assert v["k_fork"] * eq.fork_sag == pytest.approx((front - below) * axis_z, rel=2e-3)
    # a plausibility band only: the paper gives no sag value (section 3.1:
    # the real and virtual sag differ, the real fork's stick-slip)
    assert 0.005 < eq.fork_sag < 0.03


def test_closures_hold_at_equilibrium(test_rider):
    model, eq = test_rider
    assert eq.closure_residual < 1e-10
    assert np.max(np.abs(model.closure_residuals(eq.q))) < 1e-10


def test_equilibrium_is_at_rest(test_rider):
    model, eq = test_rider
    udot, _ = model.native.accelerations(eq.q, eq.u, model.p)
    assert np.max(np.abs(udot)) < 1e-6


def test_quasi_static_nose_over_deceleration_near_the_paper(test_rider):
    """Reproduced, not calibrated: g c / h of the combined centre of mass
    rests on the rider's body (ANSUR II, de Leva) and the assumed posture
    angles (riders.toml), none chosen for it. Measured 6.60 m/s^2 (+3 %)."""
    _, eq = test_rider
    # the paper's 6.4 m/s^2 within 5 %
    assert eq.nose_over_deceleration == pytest.approx(number("rear_liftoff_deceleration"),
                                                      rel=0.05)


@pytest.mark.parametrize("name", ["male_p5", "male_p50", "male_p95", "female_p5",
                                  "female_p50", "female_p95"])
def test_every_rider_sits_in_equilibrium(name):
    model = BrakingModel.for_rider(name)
    eq = model.static_equilibrium()
    assert sum(eq.wheel_loads) == pytest.approx(eq.total_mass * G, rel=1e-9)
    assert eq.closure_residual < 1e-10
    # bigger riders sit higher; the COM stays between the wheels
    assert 0.8 < eq.com_height < 1.15
    assert 0 < eq.com_to_front_contact < eq.wheelbase


def test_rider_list():
    assert rider_names() == ["test_rider", "male_p5", "male_p50", "male_p95", "female_p5",
                             "female_p50", "female_p95"]


def test_brake_torque_follows_the_papers_friction_law(test_rider):
    # T = 2 mu p A r_eff (2/pi) atan(omega r_eff / v_char), Maier et al. eq. 1
    # with F_N = p A on each of the two pad faces (the hardware: data/brake.toml)
    model, eq = test_rider
    v = model.parameters.values
    u = np.zeros(model.n)
    pressure = 80e5
    for omega in (-3.0, -1e-3, 0.0, 1e-3, 0.05, 15.0):
        u[model.index("theta_F")] = omega
        front, rear = model.brake_torques(eq.q, u, pressure, 0.0)
        expected = (2 * v["mu_pad"] * pressure * v["A_piston"] * v["r_brake_F"] * 2 / math.pi
                    * math.atan(omega * v["r_brake_F"] / v["v_char"]))
        assert front[0] == pytest.approx(expected, rel=1e-12, abs=1e-12)
        assert rear[0] == 0.0


def test_casadi_functions_equal_the_generated_c(test_rider):
    from bikemodels._generated import braking_ebike_casadi  # casadi: a [test] dependency

    model, eq = test_rider
    fs = braking_ebike_casadi.functions(["eom", "energy", "tyres", "events"])
    q, u = model.rolling_state(eq.q, 5.0)
    u = u + 0.05 * np.sin(np.arange(model.n))  # not a special state
    x, r = np.array([-0.02, -0.05]), np.array([60e5, 10e5, 5.0])
    # CasADi's r also holds the road lookups' values and slopes (flat road: 0)
    rc = np.concatenate([r, np.zeros(2 * model.native.manifest["sizes"]["n_lookups"])])
    for name, args in (("eom", (q, u, x, rc, model.p)), ("energy", (q, u, x, rc, model.p)),
                       ("tyres", (q, u, x, rc, model.p)), ("events", (q, u, x, rc, model.p))):
        c = model.native.evaluate(name, q=q, u=u, x=x, r=r, p=model.p)
        cas = np.array(fs[name](*args)).ravel()
        assert np.allclose(cas, c, rtol=1e-11, atol=1e-9 * np.max(np.abs(c))), name


def test_quasi_static_nose_over_deceleration_takes_the_models_gravity():
    g = 9.5  # not the default 9.81
    eq = BrakingModel.for_rider("test_rider", g=g).static_equilibrium()
    assert eq.g == g
    assert sum(eq.wheel_loads) == pytest.approx(eq.total_mass * g, rel=1e-9)
    assert eq.nose_over_deceleration == pytest.approx(g * eq.com_to_front_contact
                                                      / eq.com_height, rel=1e-15)
