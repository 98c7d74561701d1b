"""One plant stepped from several threads: refused, never corrupted.

The native step runs without the GIL; two threads stepping one plant raced
on its state and workspace ("projection did not converge", non-finite
states, a clock that counted steps that never happened). A call while
another runs is now refused with ConcurrentUseError, and the plant's clock
and state are exactly those of the calls that ran, one after the other.
"""
import threading

import numpy as np
import pytest

from bikemodels._native.braking_ebike import CONTROLLER
from bikemodels.braking import BrakingModel
from bikemodels.errors import ConcurrentUseError

KMH, BAR = 1 / 3.6, 1e5
DT = 1e-3
THREADS, CALLS = 4, 40


@pytest.fixture(scope="module")
def model():
    return BrakingModel.for_rider("test_rider", grip="good")


def _hammer(call):
    """``call()`` CALLS times from each of THREADS threads started together:
    (calls that ran, calls refused, any other exceptions)."""
    start = threading.Barrier(THREADS)
    ran, refused, other = [], [], []

    def worker():
        start.wait()
        for _ in range(CALLS):
            try:
                call()
                ran.append(1)
            except ConcurrentUseError:
                refused.append(1)
            except Exception as exc:  # noqa: BLE001 (what the test is about)
                other.append(exc)

    threads = [threading.Thread(target=worker) for _ in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return len(ran), len(refused), other


def _replay(model, steps, step):
    """A fresh plant stepped ``steps`` times in one thread."""
    plant = model.plant(20 * KMH)
    for _ in range(steps):
        step(plant)
    return plant


@pytest.mark.parametrize("layer", ["braking", "native"])
def test_four_threads_on_one_plant_leave_the_state_of_the_calls_that_ran(model, layer):
    plant = model.plant(20 * KMH)
    if layer == "braking":
        def step(p):
            p.step(DT, p_front=30 * BAR)
    else:
        def step(p):
            p.native_plant.step(DT, [30 * BAR, 0.0, 0.0])
    ran, refused, other = _hammer(lambda: step(plant))
    assert other == [], other
    assert ran + refused == THREADS * CALLS and ran >= 1
    assert plant.t == pytest.approx(ran * DT, rel=1e-12)
    alone = _replay(model, ran, step)
    np.testing.assert_array_equal(plant.native_plant.y, alone.native_plant.y)
    np.testing.assert_array_equal(plant.native_plant.q, alone.native_plant.q)
    assert np.all(np.isfinite(plant.native_plant.y))


def test_a_call_while_a_run_is_in_progress_is_refused(model):
    """Deterministic: the controller, called by the run's C loop, calls the
    plant it runs in: a second call while the first is running."""
    plant = model.plant(20 * KMH)
    seen = []

    def reenter(t, y, q, u, r, user):
        for call in (lambda: plant.step(DT), lambda: plant.native_plant.step(DT),
                     lambda: plant.native_plant.y, lambda: plant.outputs()):
            try:
                call()
                seen.append("ran")
            except ConcurrentUseError as exc:
                seen.append(str(exc))
        return 1  # stop before the first step

    controller = CONTROLLER(reenter)
    df = plant.run(DT, 5, controller)
    assert len(seen) == 4 and all("another thread" in s for s in seen), seen
    assert len(df) == 1 and plant.t == 0.0  # nothing ran but the run itself
    plant.step(DT)  # and the plant works after it
    assert plant.t == pytest.approx(DT)


def test_plants_of_their_own_run_in_threads_without_refusal(model):
    plants = [model.plant(20 * KMH) for _ in range(THREADS)]
    errors = []

    def drive(p):
        try:
            for _ in range(CALLS):
                p.step(DT, p_front=30 * BAR)
        except Exception as exc:  # noqa: BLE001
            errors.append(exc)

    threads = [threading.Thread(target=drive, args=(p,)) for p in plants]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    for p in plants[1:]:
        np.testing.assert_array_equal(p.native_plant.y, plants[0].native_plant.y)
