"""The anti-lock controller of examples/abs_controller.py closes the loop around the
FMU and reproduces the C controller loop (BrakingPlant.run with the compiled
abs_controller.c, the plant's instruments on as the FMU's): the same pressures,
the same run, the same readings."""
import ctypes
import importlib.util

import numpy as np
import pytest

from bikemodels._native.braking_ebike import CONTROLLER
from bikemodels.braking import SensorSpec
from tests.fmu.conftest import DT, SPEED
from tests.fmu.slaves import Slave
from tests.paths import ROOT

_spec = importlib.util.spec_from_file_location("abs_controller",
                                               ROOT / "examples" / "abs_controller.py")
example = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(example)


def fmu_speeds(model, out):
    """The speeds python_control reads, from the FMU's outputs: with the settings'
    R0 set to 1 (below) its wheel speed (u[pitch] + u[theta_F]) R0 is the FMU's
    front_wheel_speed, bit for bit (the same sum and product, made in the FMU)."""
    u = np.zeros(model.n)
    u[model.index("x")] = out["vehicle_speed"]
    u[model.index("pitch")] = out["front_wheel_speed"]
    return u


@pytest.mark.parametrize("version", [3, 2])
def test_the_controller_around_the_fmu_runs_as_the_c_loop(models, exported, tmp_path,
                                                         version):
    model = models["lockup"]
    state = example.settings(model, DT)
    c_loop = model.plant(SPEED, sensors=SensorSpec()).run(
        DT, 6000, example.build(tmp_path, CONTROLLER), ctypes.pointer(state))
    _, folder = exported("lockup", version)
    fmu = Slave(folder).initialize()
    state = example.settings(model, DT)
    state.R0 = 1.0  # see fmu_speeds
    rows, pressures = [fmu.get(*fmu.outputs)], []
    while (p := example.python_control(state, fmu_speeds(model, rows[-1]))) is not None:
        pressures.append(p)
        rows.append(fmu.step(DT, p_front=p))
    fmu.free()
    assert len(rows) == len(c_loop) > 1000  # both stopped by the controller at v_stop
    assert np.array_equal(pressures, c_loop.p_front[:-1])
    for name in fmu.outputs:
        # The IMU's specific force needs the accelerations at the dependent
        # coordinates, which run's rows project again from a chained warm
        # start (BrakingPlant._run): equal to the Newton tolerance's
        # amplification, ~1e-11 m/s^2 (against the stepped plant: 1e-12,
        # tests/fmu/test_sensors.py).
        tol = 1e-10 if name in ("imu_fx", "imu_fz") else 1e-12
        assert np.allclose([r[name] for r in rows], c_loop[name], rtol=tol, atol=tol), name
    assert 0 < min(pressures[100:]) and max(pressures) < 100e5  # it modulated
