"""Errors inside the FMU: a bad step size, a non-finite input or one outside its
limits, a step the model cannot take, a value that may not change: an FMI
error with a logged message naming the variable, and the instance keeps its
last good state (stepping on gives the run without the refused call)."""
import math

import numpy as np
import pytest

from bikemodels.braking import SensorSpec
from tests.fmu.conftest import BAR, DT, SPEED
from tests.fmu.slaves import Slave

VERSIONS = [3, 2]


def ramp(k):
    return min(k * DT * 1500 * BAR, 100 * BAR)


@pytest.fixture(params=VERSIONS, ids=lambda v: f"fmi{v}")
def braking(request, exported):
    _, folder = exported("lockup", request.param)
    fmu = Slave(folder).initialize()
    yield fmu
    fmu.free()


def kept(fmu):
    return fmu.get("time", *fmu.outputs, "p_front", "p_rear", "T_drive")


def test_refused_calls_keep_the_state_and_the_run_goes_on(models, braking):
    fmu, plant = braking, models["lockup"].plant(SPEED, sensors=SensorSpec())
    set_float = fmu.fmu.setFloat64 if fmu.version == 3 else fmu.fmu.setReal
    vr = {n: fmu.variables[n].valueReference for n in fmu.variables}
    refusals = [  # (a doStep of h, or values to set; words of the message)
        (0.0, ["communicationStepSize", "h = 0"]),
        (-DT, ["communicationStepSize", "h = -0.001"]),
        (math.nan, ["communicationStepSize", "positive and finite"]),
        (math.inf, ["communicationStepSize", "positive and finite"]),
        ({"p_front": math.nan}, ["p_front", "must be finite"]),
        ({"p_rear": -1.0}, ["p_rear = -1", "below its minimum 0"]),
        ({"p_front": 600 * BAR}, ["p_front = 6e+07", "above its maximum"]),
        ({"T_drive": math.inf}, ["T_drive", "must be finite"]),
        ({"p_rear": 1.0, "p_front": -1.0}, ["p_front", "minimum"]),  # all or none
        ({"vehicle_speed": 1.0}, ["vehicle_speed", "an output"]),
        ({"g": 9.7}, ["g = 9.7", "structural", "export"]),
        ({"rtol": 1e-4}, ["rtol", "fixed after initialization"]),
        ({"sample_rate": 100.0}, ["sample_rate", "a sensor setting", "fixed after "
                                                                    "initialization"]),
        ({"mu_pad": math.nan}, ["mu_pad", "must be finite"]),
    ]
    for k in range(200):
        if k % 15 == 7:  # one of the refused calls, then on with the run
            what, words = refusals[(k // 15) % len(refusals)]
            before = kept(fmu)
            if isinstance(what, dict):
                message = fmu.refused(set_float, [vr[n] for n in what], list(what.values()))
            else:
                message = fmu.refused(fmu.fmu.doStep, fmu.t, what)
            assert all(w in message for w in words), message
            assert kept(fmu) == before
        out = fmu.step(DT, p_front=ramp(k))
        ref = plant.step(DT, p_front=ramp(k))
        for name in fmu.outputs:
            assert out[name] == pytest.approx(ref[name], rel=1e-12, abs=1e-12), (k, name)


def test_a_structural_parameter_takes_its_own_value_and_a_tunable_one_any(braking):
    fmu = braking
    g = fmu.get("g")["g"]
    fmu.set(g=g)  # as importers set every start value: accepted
    fmu.set(mu_pad=0.0)  # the brake's pads slip: no torque however hard the lever
    for k in range(100):
        out = fmu.step(DT, p_front=100 * BAR)
    assert out["front_wheel_speed"] == pytest.approx(out["vehicle_speed"], rel=0.02)


def test_int_controls_and_steps_outside_step_mode(exported):
    _, folder = exported("lockup", 3)
    fmu = Slave(folder)
    assert "only in step mode" in fmu.refused(fmu.fmu.doStep, 0.0, DT)
    vr = fmu.variables["substeps"].valueReference
    assert "substeps = 0" in fmu.refused(fmu.fmu.setInt32, [vr], [0])
    fmu.set(substeps=32)  # above max_substeps (16) until it is raised too
    fmu.fmu.enterInitializationMode(startTime=0.0)
    message = fmu.refused(fmu.fmu.exitInitializationMode)
    assert "max_substeps = 16" in message and "substeps = 32" in message
    fmu.set(max_substeps=64)
    fmu.fmu.exitInitializationMode()
    assert "fixed after initialization" in fmu.refused(fmu.fmu.setInt32, [vr], [2])
    assert fmu.get("substeps", "max_substeps") == {"substeps": 32, "max_substeps": 64}
    fmu.step(DT, p_front=10 * BAR)
    fmu.free()


@pytest.mark.parametrize("version", VERSIONS)
def test_a_failed_step_is_logged_and_the_state_kept(models, exported, version):
    # a roll torque the model cannot integrate in one step (its reduced mass
    # matrix turns singular on the way), as the native plant refuses it
    bike = models["whipple"]
    _, folder = exported("whipple", version)
    fmu = Slave(folder).initialize()
    q, u = bike.upright_state(5.0, roll=0.02, roll_rate=0.3)
    plant = bike.native.plant(bike.reduced_state(q, u), bike.p, q_guess=q)
    for _ in range(10):
        fmu.step(DT)
        plant.step(DT)
    before = fmu.get("time", *fmu.outputs)
    assert before["time"] == pytest.approx(0.01)
    fmu.set(T_roll=1e20)
    message = fmu.refused(fmu.fmu.doStep, fmu.t, DT)
    assert "the step from t = 0.01" in message and "failed" in message
    assert "T_roll = 1e+20" in message and "the state stays at" in message
    assert fmu.get("time", *fmu.outputs) == before
    with pytest.raises(ValueError, match="singular"):
        plant.step(DT, [1e20, 0.0, 0.0])
    for _ in range(100):  # and on from there, as the native plant
        out = fmu.step(DT, T_roll=0.0)
        plant.step(DT, [0.0, 0.0, 0.0])
    assert np.allclose([out[n] for n in bike.state_names], plant.y, rtol=1e-12, atol=1e-12)
    fmu.free()
