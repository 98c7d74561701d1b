"""The braking model's generated outputs read by slot name agree with the physics.

Each named slot is checked against a value computed without the generated
layout: the wheel loads carry the weight of all the bodies' masses, the
rear hub is the coordinates' origin, the tyre deflections are the hub
heights below R0, rolling without slip has zero slip speeds, the sensor
rows map speeds to the sensor's velocity in frame axes, a joint angle moves
only its own loop's closures.
"""
import math

import numpy as np
import pytest

from bikemodels.braking import BrakingModel

MASSES = ["m_frame", "m_das", "m_saddle", "m_stanchion", "m_handlebar", "m_dip", "m_wheel_R",
          "m_wheel_F", "m_head", "m_torso", "m_pelvis", "m_upper_arm", "m_lower_arm", "m_hand",
          "m_thigh", "m_shank", "m_foot"]


@pytest.fixture(scope="module")
def at_rest():
    model = BrakingModel.for_rider("test_rider", grip="good")
    return model, model.static_equilibrium().q


def _named(model, function, q, u=None, x=None, r=None):
    """{slot name: value} of one generated output."""
    u = np.zeros(model.n) if u is None else u
    out = model.native.evaluate(function, q=q, u=u, x=x, r=r, p=model.p)
    return {name: out[k] for name, k in model.native.output_slots(function).items()}


def test_wheel_loads_by_name_carry_the_weight_at_rest(at_rest):
    model, q = at_rest
    v = model.parameters.values
    mass = sum(v[name] for name in MASSES)
    tyres, points = _named(model, "tyres", q), _named(model, "points", q)
    assert points["total_mass"] == pytest.approx(mass, rel=1e-14)
    assert tyres["rear_fz"] + tyres["front_fz"] == pytest.approx(mass * v["g"], rel=1e-9)
    # moments about the rear contact (below the rear hub): N_f L = m g b
    wheelbase = points["front_hub_x"] - points["rear_hub_x"]
    lever = points["com_x"] - points["rear_hub_x"]
    assert tyres["front_fz"] * wheelbase == pytest.approx(mass * v["g"] * lever, rel=1e-8)
    assert 0 < lever < wheelbase
    assert tyres["rear_fx"] == pytest.approx(0.0, abs=1e-9)  # standing: no slip force
    assert tyres["front_fx"] == pytest.approx(0.0, abs=1e-9)


def test_hubs_and_deflections_by_name_follow_the_coordinates(at_rest):
    model, q = at_rest
    v = model.parameters.values
    tyres, points = _named(model, "tyres", q), _named(model, "points", q)
    assert points["rear_hub_x"] == q[model.index("x")]  # hub A: the coordinates' origin
    assert points["rear_hub_z"] == q[model.index("z")]
    for wheel in ("rear", "front"):  # flat road: deflection R0 - hub height
        assert tyres[f"{wheel}_deflection"] == pytest.approx(
            v["R0"] - points[f"{wheel}_hub_z"], rel=1e-12)
        assert tyres[f"{wheel}_fz"] == pytest.approx(v["k_tyre"] * tyres[f"{wheel}_deflection"],
                                                     rel=5e-4)  # the smooth contact law
    events = _named(model, "events", q)
    assert events["rear_contact"] == tyres["rear_deflection"]
    assert events["nose_over"] == pytest.approx(points["com_x"] - points["front_hub_x"],
                                                rel=1e-12)


def test_rolling_without_slip_by_name(at_rest):
    model, q = at_rest
    speed = 5.0
    q, u = model.rolling_state(q, speed)
    tyres = _named(model, "tyres", q, u)
    for wheel in ("rear", "front"):
        assert tyres[f"{wheel}_vx"] == pytest.approx(speed, rel=1e-12)
        assert tyres[f"{wheel}_vsx"] == pytest.approx(0.0, abs=1e-12)
        assert tyres[f"{wheel}_kappa"] == pytest.approx(0.0, abs=1e-12)
    x = np.array([-0.01, -0.03])  # transient slips: the states themselves
    tyres = _named(model, "tyres", q, u, x=x)
    assert (tyres["rear_kappa_t"], tyres["front_kappa_t"]) == (x[0], x[1])


def test_sensor_rows_by_name_map_the_speeds_to_its_velocity(at_rest):
    model, q = at_rest
    rng = np.random.default_rng(3)
    u = model.full_speeds(q, rng.uniform(-1, 1, len(model.ind_u)))
    h = 1e-6  # central differences of the sensor position along u
    ahead = _named(model, "points", q + h * u)
    behind = _named(model, "points", q - h * u)
    velocity = np.array([ahead["sensor_x"] - behind["sensor_x"],
                         ahead["sensor_z"] - behind["sensor_z"]]) / (2 * h)
    pitch = q[model.index("pitch")]
    frame_x = np.array([math.cos(pitch), -math.sin(pitch)])  # pitch nose down, in road axes
    frame_z = np.array([math.sin(pitch), math.cos(pitch)])
    sensor = _named(model, "sensor", q, u)
    for axis, direction in (("x", frame_x), ("z", frame_z)):
        row = np.array([sensor[f"row_{axis}_{c}"] for c in model.coordinate_names])
        assert row @ u == pytest.approx(direction @ velocity, rel=1e-7, abs=1e-9)


def test_closures_by_name_belong_to_their_loop(at_rest):
    model, q = at_rest
    names = model.native.manifest["constraints"]["holonomic"]
    before = _named(model, "holonomic", q)
    assert max(abs(before[n]) for n in names) < 1e-10
    for joint, loop, other in (("wrist", "hand", "foot"), ("ankle", "foot", "hand")):
        moved = q.copy()
        moved[model.index(joint)] += 1e-3
        after = _named(model, "holonomic", moved)
        assert abs(after[f"{loop}_angle"] - before[f"{loop}_angle"]) == pytest.approx(1e-3,
                                                                                      rel=1e-9)
        for name in (f"{other}_x", f"{other}_z", f"{other}_angle"):
            assert after[name] == before[name]


def test_brake_slots_by_name(at_rest):
    model, q = at_rest
    v = model.parameters.values
    u = np.zeros(model.n)
    u[model.index("theta_F")] = 10.0
    brakes = _named(model, "brakes", q, u, r=np.array([80e5, 20e5, 0.0]))
    assert brakes["front_clamp"] == pytest.approx(80e5 * v["A_piston"], rel=1e-15)
    assert brakes["rear_clamp"] == pytest.approx(20e5 * v["A_piston"], rel=1e-15)
    assert brakes["front_torque"] > 0 and brakes["rear_torque"] == 0.0  # rear wheel at rest
