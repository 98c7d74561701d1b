"""Stepped by FMPy, the FMUs give the plant's run: every output of the braking FMU
equals BrakingPlant.step through a lock-up and a nose-over, and the Whipple FMU
equals its native Plant.step, for FMI 3 and FMI 2 (to 1e-12; the same C), at a fixed
step and at steps of changing length; the braking FMU's instruments as the plant's
with sensors=SensorSpec() (tests/fmu/test_sensors.py: other settings)."""
import numpy as np
import pytest

from bikemodels.braking import SensorSpec
from bikemodels.braking.sensors import UNITS as SENSOR_READINGS
from tests.fmu.conftest import BAR, DT, SPEED, WHIPPLE
from tests.fmu.slaves import Slave

RAMP = 1500 * BAR  # Pa/s to 100 bar, as tests/braking/test_manoeuvre.py


def ramp(k):
    return min(k * DT * RAMP, 100 * BAR)


def assert_same(fmu_rows, plant_rows, names):
    for name in names:
        a = np.array([row[name] for row in fmu_rows])
        b = np.array([row[name] for row in plant_rows])
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12), (name, np.abs(a - b).max())


def plant_outputs(row):
    """The plant's outputs the FMU gives: all but the time (the instruments'
    readings included)."""
    return [n for n in row if n != "time"]


def braking_run(models, exported, key, version, steps):
    _, folder = exported(key, version)
    fmu = Slave(folder).initialize()
    plant = models[key].plant(SPEED, sensors=SensorSpec())  # the FMU's default settings
    rows = [(fmu.get(*fmu.outputs), plant.outputs())]
    for k in range(steps):
        rows.append((fmu.step(DT, p_front=ramp(k)), plant.step(DT, p_front=ramp(k))))
    fmu.free()
    return [a for a, _ in rows], [b for _, b in rows]


@pytest.mark.parametrize("version", [3, 2])
def test_lockup_run_equals_the_plant(models, exported, version):
    fmu_rows, plant_rows = braking_run(models, exported, "lockup", version, 500)
    names = plant_outputs(plant_rows[0])
    assert set(fmu_rows[0]) == set(names)  # every output of BrakingPlant.outputs()
    assert set(SENSOR_READINGS) < set(names)
    assert_same(fmu_rows, plant_rows, names)
    # the front wheel locked, the bike still rolling
    assert plant_rows[-1]["front_wheel_speed"] < 0.01 < 4.0 < plant_rows[-1]["vehicle_speed"]


@pytest.mark.parametrize("version", [3, 2])
def test_nose_over_run_equals_the_plant(models, exported, version):
    fmu_rows, plant_rows = braking_run(models, exported, "nose_over", version, 400)
    assert_same(fmu_rows, plant_rows, plant_outputs(plant_rows[0]))
    assert max(row["rear_lift_height"] for row in plant_rows) > 0.05  # the rear is up


@pytest.mark.parametrize("version", [3, 2])
def test_whipple_run_equals_the_native_plant(models, exported, version):
    bike = models["whipple"]
    _, folder = exported("whipple", version)
    fmu = Slave(folder).initialize()
    start = dict(WHIPPLE)
    q, u = bike.upright_state(start.pop("speed"), **start)
    plant = bike.native.plant(bike.reduced_state(q, u), bike.p, q_guess=q)
    for k in range(1500):  # a steer torque pulse and a little roll torque
        r = [0.2 * np.sin(3e-3 * k), 2.0 if 300 <= k < 400 else 0.0, 0.1]
        out = fmu.step(DT, T_roll=r[0], T_steer=r[1], T_R=r[2])
        plant.step(DT, r)
        state = [out[name] for name in bike.state_names]
        assert np.allclose(state, plant.y, rtol=1e-12, atol=1e-12), k
    assert out["rear_normal_force"] == pytest.approx(-plant.lam[0], rel=1e-12)
    assert out["front_normal_force"] == pytest.approx(-plant.lam[1], rel=1e-12)
    assert out["pitch"] == pytest.approx(plant.q[bike.coordinate_names.index("pitch")],
                                         abs=1e-15)
    front = bike.native.evaluate("contact_points", q=plant.q, u=plant.u, p=bike.p)
    assert [out["front_contact_x"], out["front_contact_y"]] == pytest.approx(front[3:5],
                                                                             rel=1e-12)
    assert abs(out["steer"]) > 1e-3  # the pulse turned it
    fmu.free()


@pytest.mark.parametrize("version", [3, 2])
def test_variable_communication_steps(models, exported, version):
    # each doStep is one plant step of its own h: 0.5, 1 and 2 ms in turn
    _, folder = exported("lockup", version)
    fmu = Slave(folder).initialize()
    plant = models["lockup"].plant(SPEED, sensors=SensorSpec())
    t = 0.0
    for k in range(300):
        h = (0.5e-3, 1e-3, 2e-3)[k % 3]
        p = min(t * RAMP, 100 * BAR)
        out, ref = fmu.step(h, p_front=p), plant.step(h, p_front=p)
        t += h
        assert out == pytest.approx({n: ref[n] for n in out}, rel=1e-12, abs=1e-12), k
    assert fmu.get("time")["time"] == pytest.approx(plant.t, rel=1e-15)
    fmu.free()
