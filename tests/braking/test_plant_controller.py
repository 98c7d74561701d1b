"""Closing the loop around the fixed-step plant in C (Plant.run, BrakingPlant.run).

The anti-lock controller of examples/abs_controller.c, compiled here with
the C compiler the build needs, is called by the plant's own C loop; the
same controller written in Python steps the plant with ``step`` and must
give the same run. Then the physics (anti-lock keeps the wheel turning
where the same pressure locks it) and the errors of a wrong controller or
a refused input.
"""
import ctypes
import importlib.util
import math

import numpy as np
import pytest

from bikemodels._native.braking_ebike import CONTROLLER
from bikemodels.braking import BrakingModel
from bikemodels.errors import BikemodelsError, ParameterError
from tests.paths import ROOT

KMH, BAR = 1 / 3.6, 1e5
DT = 1e-3

# the example's Python side (AbsState, settings, build, python_control), by path
_spec = importlib.util.spec_from_file_location("abs_controller",
                                               ROOT / "examples" / "abs_controller.py")
example = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(example)


@pytest.fixture(scope="module")
def abs_control(tmp_path_factory):
    return example.build(tmp_path_factory.mktemp("abs"), CONTROLLER)


@pytest.fixture(scope="module")
def model():
    return BrakingModel.for_rider("test_rider", grip="worst")


def _state(model):
    return example.settings(model, DT)


@pytest.fixture(scope="module")
def abs_run(model, abs_control):
    state = _state(model)
    plant = model.plant(20 * KMH)
    return plant, plant.run(DT, 6000, abs_control, ctypes.pointer(state))


def test_the_c_loop_runs_the_same_as_a_python_loop(model, abs_run):
    _, df = abs_run
    state, plant = _state(model), model.plant(20 * KMH)
    rows, pressures = [plant.outputs()], []
    while (p := example.python_control(state, plant.native_plant.u)) is not None:
        pressures.append(p)
        rows.append(plant.step(DT, p_front=p))
    assert len(rows) == len(df) > 1000  # both stopped at v_stop by the controller
    for key in ("time", "vehicle_speed", "front_wheel_speed", "front_load", "pitch"):
        assert np.allclose([r[key] for r in rows], df[key], rtol=1e-12, atol=1e-12), key
    assert np.array_equal(pressures, df.p_front[:-1])
    assert np.isnan(df.p_front.iloc[-1])


def test_anti_lock_keeps_the_wheel_turning_and_stops_sooner_than_locking(model, abs_run):
    # worst grip from 20 km/h: the controller's own pressure rise (700 bar/s
    # to its 100 bar ceiling) without control locks the front wheel; with it
    # the slip stays near the tyre's peak and the bike stops sooner
    _, df = abs_run
    moving = df[df.vehicle_speed > 1.0]
    slip = 1 - moving.front_wheel_speed / moving.vehicle_speed
    assert slip.max() < 0.2  # measured 0.08
    assert df.vehicle_speed.iloc[-1] < 0.5 < df.vehicle_speed.iloc[-2]  # stopped by v_stop
    locked = model.plant(20 * KMH)
    out, k, lock = locked.outputs(), 0, None
    while out["vehicle_speed"] >= 0.5:
        out = locked.step(DT, p_front=min(k * DT * 700 * BAR, 100 * BAR))
        k += 1
        if lock is None and out["front_wheel_speed"] < 0.01:
            lock = out["time"]
    assert lock is not None and lock < 0.3  # locked, with the bike still at speed
    # measured 2.32 s against 3.31 s (locked after 83 ms)
    assert df.time.iloc[-1] < 0.8 * out["time"]


def test_a_controller_must_be_a_c_function_of_the_prototype(model):
    plant = model.plant(20 * KMH)
    with pytest.raises(BikemodelsError, match="CONTROLLER"):
        plant.run(DT, 10, lambda *args: 0)
    other = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_double)(lambda t: 0)
    with pytest.raises(BikemodelsError, match="prototype"):
        plant.run(DT, 10, other)
    with pytest.raises(BikemodelsError, match="steps"):
        plant.run(DT, 0, CONTROLLER(lambda *args: 0))
    assert plant.t == 0.0


def test_a_controller_that_stops_at_once_leaves_one_row(model):
    plant = model.plant(20 * KMH)
    df = plant.run(DT, 10, CONTROLLER(lambda *args: 1))
    assert len(df) == 1 and df.time.iloc[0] == 0.0 and plant.t == 0.0
    assert df.vehicle_speed.iloc[0] == pytest.approx(20 * KMH, rel=1e-6)


@pytest.mark.parametrize("value, message", [(-1.0, "below its lower bound 0"),
                                            (math.nan, "not finite")])
def test_a_refused_pressure_stops_the_run_naming_the_input(model, value, message):
    plant = model.plant(20 * KMH)

    def bad(t, y, q, u, r, user):
        r[0] = value if t > 0.0045 else 10 * BAR
        return 0

    callback = CONTROLLER(bad)
    with pytest.raises(ParameterError, match=f"p_front.*{message}"):
        plant.run(DT, 100, callback)
    assert plant.t == pytest.approx(0.005)  # the steps before it stand
    assert np.all(np.isfinite(plant.native_plant.y))


def test_plants_of_one_model_run_their_controllers_in_threads(model, abs_control, abs_run):
    # the C loop runs without the GIL; each plant has its own workspace
    from concurrent.futures import ThreadPoolExecutor
    _, alone = abs_run

    def one(_):
        state = _state(model)
        return model.plant(20 * KMH).run(DT, 6000, abs_control, ctypes.pointer(state))

    with ThreadPoolExecutor(3) as pool:
        runs = list(pool.map(one, range(3)))
    for df in runs:
        assert len(df) == len(alone)
        assert np.array_equal(df.vehicle_speed, alone.vehicle_speed)
