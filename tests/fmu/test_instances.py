"""Instances: two in one process are independent (of one FMU and of two), Reset
brings an instance back to its start, and an FMU refuses a foreign token."""
import fmpy
import pytest
from fmpy.fmi3 import FMU3Slave

from bikemodels.braking import SensorSpec
from tests.fmu.conftest import BAR, DT, SPEED
from tests.fmu.slaves import Slave


def ramp(k):
    return min(k * DT * 1500 * BAR, 100 * BAR)


@pytest.mark.parametrize("version", [3, 2])
def test_two_instances_step_independently(models, exported, version):
    _, braking = exported("lockup", version)
    _, bike = exported("whipple", version)
    braked, rolling, upright = (Slave(braking, "braked").initialize(),
                                Slave(braking, "rolling").initialize(),
                                Slave(bike, "bike").initialize())
    plant = models["lockup"].plant(SPEED, sensors=SensorSpec())
    free = models["lockup"].plant(SPEED, sensors=SensorSpec())
    for k in range(300):  # interleaved: one brakes, its twin rolls on
        a = braked.step(DT, p_front=ramp(k))
        b = rolling.step(DT, p_rear=0.0)
        upright.step(DT, T_steer=0.1)
        ref_a, ref_b = plant.step(DT, p_front=ramp(k)), free.step(DT)
        for name in braked.outputs:
            assert a[name] == pytest.approx(ref_a[name], rel=1e-12, abs=1e-12), name
            assert b[name] == pytest.approx(ref_b[name], rel=1e-12, abs=1e-12), name
    assert a["front_wheel_speed"] < 0.5 * b["front_wheel_speed"]
    for fmu in (braked, rolling, upright):
        fmu.free()


@pytest.mark.parametrize("version", [3, 2])
def test_reset_restores_the_start(exported, version):
    _, folder = exported("lockup", version)
    fmu = Slave(folder)
    settings = ["p_front", "mu_pad", "rtol", "substeps", "max_substeps"]
    start = fmu.get(*settings)
    fmu.set(mu_pad=0.3, rtol=1e-4, substeps=2)
    fmu.initialize()
    first = [fmu.get(*fmu.outputs)] + [fmu.step(DT, p_front=ramp(k)) for k in range(150)]
    fmu.fmu.reset()
    fmu.t = 0.0
    assert fmu.get(*settings) == start
    fmu.set(mu_pad=0.3, rtol=1e-4, substeps=2)
    fmu.initialize()
    again = [fmu.get(*fmu.outputs)] + [fmu.step(DT, p_front=ramp(k)) for k in range(150)]
    assert again == first  # every bit
    assert first[-1]["vehicle_speed"] < first[0]["vehicle_speed"]
    fmu.free()


def test_a_foreign_instantiation_token_is_refused(exported):
    _, folder = exported("lockup", 3)
    md = fmpy.read_model_description(folder)
    log = []
    fmu = FMU3Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=folder,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
    with pytest.raises(Exception, match="instantiate"):
        fmu.instantiate(logMessage=lambda env, status, category, message: log.append(
            message.decode()))
    assert log and "is not this FMU's" in log[0]
