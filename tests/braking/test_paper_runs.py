"""The paper's two described runs, with what the model gives beside what
the paper reports (Maier et al. 2017; the validation table in
tests/data/published/braking.md)."""
import pytest

from bikemodels.braking import BrakingModel, Manoeuvre, run, trapezoid
from tests.oracles.published_braking import number

KMH = 1 / 3.6
BAR = 1e5


def test_section_3_1_strong_braking_at_15_kmh():
    """Section 3.1, Fig. 7: 15 km/h on dry concrete (normal grip), the
    front brake to 80 bar at 250 bar/s. The paper: the front wheel rolls
    to the stop; "only the virtual longitudinal acceleration falls below
    the critical [-6.4 m/s^2]"; the model's rear "lifts off a little bit",
    the real one does not. The model: no lock; the deceleration passes
    6.4 m/s^2 (peak 7.29); the rear lifts off at 0.31 s (74 bar, 6.76 m/s^2)
    and, differing from the paper, rises 0.27 m before the bike stands
    (0.93 s, 1.80 m): at 80 bar it is past its lift-off pressure."""
    model = BrakingModel.for_rider("test_rider", grip="normal")
    res = run(model, Manoeuvre(15 * KMH, trapezoid(250 * BAR, 80 * BAR, 3.0), free_roll=0.1))
    assert res.stats["ended_by"] == "standstill"
    assert res.events["front_lockup"] is None
    assert res.summary["peak_deceleration"] > number("rear_liftoff_deceleration")
    assert res.events["rear_liftoff"] is not None


@pytest.fixture(scope="module")
def worst_grip():
    return BrakingModel.for_rider("test_rider", grip="worst")


def test_20_kmh_lockup_run_rear_stays_down_and_the_front_slides(worst_grip):
    """Sections 3.3 and 4.3, Fig. 9: 20 km/h on wet polished concrete (here
    the worst grip, wet cobblestone), high pressure. The paper: the front
    slip rises to 100 % while the rear wheel keeps turning; it slides on
    mu_x,S. The model at 700 bar/s to 100 bar: locks at 72.6 ms, the front
    slip reaches 1, the rear neither lifts nor stops."""
    res = run(worst_grip, Manoeuvre(20 * KMH, trapezoid(700 * BAR, 100 * BAR, 0.4),
                                    free_roll=0.1))
    assert res.events["front_lockup"] is not None and res.events["rear_liftoff"] is None
    assert res.signals.front_brake_slip.max() > 0.98
    assert res.signals.rear_wheel_speed.iloc[-1] > 0.5 * 20 * KMH


def test_20_kmh_lockup_time_calibrated_to_the_papers_window_by_the_700_bar_s_gradient(
        worst_grip):
    """A calibration through the input: the paper gives no pressure
    gradient for its lock-up run (Fig. 9: ~100 ms at 20 km/h; 70 ms "in
    the worst case", over speeds, section 4.3). The gradient chosen here,
    700 bar/s, is the paper's panic gradient for nose-over (section 4.2);
    the lock-up time follows it (300 -> 1500 bar/s: 141 -> 41 ms,
    test_lockup_spin_down.py checks that dependence by hand), and ~460 bar/s
    gives the paper's 100 ms. Measured: 72.6 ms."""
    res = run(worst_grip, Manoeuvre(20 * KMH, trapezoid(700 * BAR, 100 * BAR, 0.3),
                                    free_roll=0.1))
    lock = res.events["front_lockup"]
    assert number("lockup_time_min") <= lock["time"] <= number("lockup_time_max")
