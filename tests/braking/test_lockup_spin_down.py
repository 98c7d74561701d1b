"""Front-wheel lock-up time against a hand model of the wheel's spin-down
(tests/oracles/front_wheel_spin_down.py: the braked wheel's inertia under
the pad torque against the tyre's Fx at the transferred load), over the
pressure gradients and speeds of the paper's lock-up runs (sections 3.3,
4.3): 300-1500 bar/s, 10-25 km/h, on the worst grip."""
import pytest

from bikemodels.braking import BrakingModel, Manoeuvre, run, trapezoid
from tests.oracles.front_wheel_spin_down import lockup_time

KMH = 1 / 3.6
BAR = 1e5


@pytest.fixture(scope="module")
def worst_grip():
    return BrakingModel.for_rider("test_rider", grip="worst")


@pytest.mark.parametrize("kmh", [10, 25])
@pytest.mark.parametrize("rate", [300, 800, 1500])
def test_lockup_time_follows_the_spin_down_of_the_front_wheel(worst_grip, rate, kmh):
    model = worst_grip
    res = run(model, Manoeuvre(kmh * KMH, trapezoid(rate * BAR, 100 * BAR, 0.4), free_roll=0.1))
    lock = res.events["front_lockup"]
    assert lock is not None and res.events["rear_liftoff"] is None
    hand = lockup_time(model, kmh * KMH, rate * BAR, 100 * BAR)
    # measured (model / hand, ms) at 300, 800, 1500 bar/s: 10 km/h 119.9/122.7,
    # 53.1/56.2, 32.5/34.9; 25 km/h 149.1/147.8, 70.8/72.1, 45.3/46.8: the
    # model up to 6.8 % sooner at the steeper gradients (the hand model has
    # no fork, no pitch)
    assert lock["time"] == pytest.approx(hand, rel=0.10)
