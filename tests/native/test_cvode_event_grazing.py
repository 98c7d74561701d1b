"""Event functions that graze zero do not end an integration.

The rear tyre of a bike braked just hard enough to unload it touches the
road's level tangentially: its deflection falls to zero and comes back, or
lifts by a fraction of a millimetre. CVODE aborts a run ("cvRcheck2: Root
found at and very near t") when an event function is exactly zero at a
reported root and just past it; bm_cvode.c steps past such a root. Here the
rear-contact event sits at zero clearance (LIFT_CLEARANCE = 0, not the
run's 1 mm modelling choice) and the front pressure is swept through the
levels where the rear wheel just barely lifts.
"""
import pytest

import bikemodels.braking.manoeuvre as manoeuvre
from bikemodels.braking import BrakingModel, Manoeuvre, run, trapezoid

KMH, BAR = 1 / 3.6, 1e5


@pytest.fixture(scope="module")
def model():
    return BrakingModel.for_rider("test_rider", grip="good")


@pytest.mark.parametrize("level", [56.0, 57.0, 58.0, 59.0, 60.0])
def test_rear_wheel_grazing_the_road_runs_through(model, level, monkeypatch):
    monkeypatch.setattr(manoeuvre, "LIFT_CLEARANCE", 0.0)
    res = run(model, Manoeuvre(20 * KMH, trapezoid(700 * BAR, level * BAR, 0.3),
                               free_roll=0.1, after=0.3))
    assert res.stats["ended_by"] == "input ended"  # no abort, no stop
    s = res.signals
    lifted = s.time[s.rear_lift_height > 0].to_numpy()
    ev = res.events
    if lifted.size == 0:  # no sample in the air: at most a touch between samples
        return
    # every sample in the air lies between the located lift-off and landing
    assert ev["rear_liftoff"] is not None and ev["rear_landing"] is not None
    assert ev["rear_liftoff"]["time"] <= lifted[0] + 1e-9
    assert ev["rear_liftoff"]["time"] > lifted[0] - 1e-3 - 1e-9  # 1 ms samples
    assert ev["rear_landing"]["time"] >= lifted[-1] - 1e-9
    assert ev["rear_landing"]["time"] < lifted[-1] + 1e-3 + 1e-9
    assert s.closure_residual.max() < 1e-9  # measured ~1e-13


# Runs that aborted at the lift-off root ("cvRcheck2: Root found at and very
# near t"), found by sweeping 50-100 bar, 300-1500 bar/s, 15 and 20 km/h at
# zero clearance (5 of 240 runs each): with bm_cvode.c of commit 9c013bc, and
# with today's bm_cvode.c built without the sign-keeping of exact zeros (its
# other changes move the steps, so the aborting runs move too). Now: 0 of 240.
ABORTED_BEFORE = [(700, 72.5, 20), (700, 75.0, 15), (1500, 77.5, 15), (1500, 80.0, 20),
                  (1500, 82.5, 15)]
ABORTED_WITHOUT_THE_FIX = [(700, 75.0, 20), (1500, 67.5, 20), (1500, 82.5, 20),
                           (1500, 85.0, 20)]


@pytest.mark.parametrize("rate, level, speed", ABORTED_BEFORE + ABORTED_WITHOUT_THE_FIX)
def test_lift_off_root_at_zero_clearance_is_stepped_past(model, rate, level, speed,
                                                         monkeypatch):
    monkeypatch.setattr(manoeuvre, "LIFT_CLEARANCE", 0.0)
    res = run(model, Manoeuvre(speed * KMH, trapezoid(rate * BAR, level * BAR, 0.3),
                               free_roll=0.1, after=0.5))
    ev = res.events
    assert res.stats["ended_by"] == "input ended"
    assert ev["rear_liftoff"] is not None and ev["rear_landing"] is not None
    s = res.signals
    lifted = s.time[s.rear_lift_height > 0].to_numpy()
    # the located lift-off and landing bracket the samples in the air, to 1 ms
    assert lifted[0] - 1e-3 - 1e-9 < ev["rear_liftoff"]["time"] <= lifted[0] + 1e-9
    assert lifted[-1] - 1e-9 <= ev["rear_landing"]["time"] < lifted[-1] + 1e-3 + 1e-9


def test_a_graze_and_a_clear_lift_share_the_threshold(model, monkeypatch):
    """Just below the lift-off pressure the rear never leaves; above it, it does."""
    monkeypatch.setattr(manoeuvre, "LIFT_CLEARANCE", 0.0)
    low = run(model, Manoeuvre(20 * KMH, trapezoid(700 * BAR, 50 * BAR, 0.3), free_roll=0.1))
    high = run(model, Manoeuvre(20 * KMH, trapezoid(700 * BAR, 70 * BAR, 0.3), free_roll=0.1))
    assert low.events["rear_liftoff"] is None and low.signals.rear_lift_height.max() == 0.0
    assert high.events["rear_liftoff"] is not None
    assert high.signals.rear_lift_height.max() > 0.01  # measured 0.022 m
