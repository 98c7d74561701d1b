"""Recovery maps (bikemodels.whipple.recovery): the nonlinear basin agrees with
the linear analysis where it must, and does not depend on how it is computed.

Kept cheap: a few speeds, kicks up to 3 rad/s (the benchmark's basin is
about 2.3 rad/s at 4.5 m/s), 20 s horizons; the longer comparison is slow.
"""
import numpy as np
import pytest

from bikemodels.errors import BikemodelsError, ParameterError
from bikemodels.whipple import Whipple, recovery
from bikemodels.whipple.model import ROLL_LIMIT
from bikemodels.whipple.recovery_map import classify, kick_outcome, kicked_run, scan_sign
from bikemodels.whipple.recovery_thresholds import FALL_ROLL

from tests.oracles import published

MAX_KICK = 3.0  # rad/s
HORIZON = 20.0  # s
TOLERANCE = 0.01  # rad/s: bisection to 1/300 of the largest kick


@pytest.fixture(scope="module")
def benchmark_map():
    # 3 m/s: weave unstable; 4.5 m/s: self-stable, the basin bounded by falls;
    # 8 m/s: capsize unstable (slowly: +0.14 /s)
    return recovery("roll-rate", [3.0, 4.5, 8.0], max_kick=MAX_KICK, horizon=HORIZON,
                    tolerance=TOLERANCE)


def test_zero_outside_the_self_stable_range_and_not_inside(benchmark_map):
    frame, tol = benchmark_map.frame, benchmark_map.tolerance
    weave, capsize = (published.characteristic(k) for k in ("weave_speed", "capsize_speed"))
    outside = (frame.speed < weave) | (frame.speed > capsize)
    assert list(outside) == [True, False, True]
    assert list(frame.linear_stable) == [False, True, False]
    for column in ("recovered_positive", "recovered_negative"):
        assert (frame[column][outside] <= tol).all(), frame[column]
        # inside, a kick of a third of a radian per second is survived
        assert (frame[column][~outside] > 100 * tol).all(), frame[column]


def test_plus_and_minus_kicks_agree_for_the_symmetric_benchmark(benchmark_map):
    frame = benchmark_map.frame
    diff = (frame.recovered_positive - frame.recovered_negative).abs()
    assert (diff <= benchmark_map.tolerance).all(), frame


def test_the_first_failing_kick_lies_within_the_tolerance_above_the_value(benchmark_map):
    frame = benchmark_map.frame
    gap = frame.first_failing_positive - frame.recovered_positive
    assert ((gap > 0) & (gap <= benchmark_map.tolerance)).all(), frame
    # and it fails for the reason given: run it again
    row = frame.iloc[1]
    again = kicked_run(Whipple(), 4.5, "roll-rate", row.first_failing_positive, horizon=HORIZON)
    assert not classify(again, HORIZON).recovered
    assert classify(again, HORIZON).reason == row.failure_positive


def _peaks(t, x):
    """Times and values of the local maxima of |x| (parabolic interpolation)."""
    a = np.abs(x)
    k = np.flatnonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:])) + 1
    y0, y1, y2 = a[k - 1], a[k], a[k + 1]
    shift = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    dt = t[1] - t[0]
    return t[k] + shift * dt, y1 - 0.25 * (y0 - y2) * shift


@pytest.mark.parametrize("speed", [4.5, 5.0])
def test_small_kicks_decay_at_the_least_damped_linear_rate(speed):
    """4.5 m/s: the weave pair is least damped (-0.263 +- 3.73i /s), the
    capsize root -0.725 /s; 5 m/s: the capsize root (-0.323 /s), the weave
    -0.775 /s. After 12 s the faster mode is below 0.5 % of the slower."""
    bike = Whipple()
    ev = bike.stability(np.array([speed])).eigenvalues[0]
    slowest = ev[np.argmax(ev.real)]
    t = np.linspace(0.0, 30.0, 3001)
    run = kicked_run(bike, speed, "roll-rate", 1e-3, horizon=30.0, t_eval=t, rtol=1e-10)
    assert run.termination is None
    roll = run.y[:, bike.state_names.index("roll")]
    late = t >= 12.0
    if slowest.imag != 0:  # oscillatory: the envelope through the peaks
        times, values = _peaks(t[late], roll[late])
    else:
        times, values = t[late], np.abs(roll[late])
    rate = np.polyfit(times, np.log(values), 1)[0]
    assert rate == pytest.approx(slowest.real, rel=0.01)


def test_halving_rtol_moves_no_value_by_more_than_the_tolerance(benchmark_map):
    finer = recovery("roll-rate", [4.5], max_kick=MAX_KICK, horizon=HORIZON, rtol=0.5e-8,
                     tolerance=TOLERANCE)
    coarse = benchmark_map.frame[benchmark_map.frame.speed == 4.5]
    for column in ("recovered_positive", "recovered_negative"):
        assert abs(finer.frame[column].iloc[0] - coarse[column].iloc[0]) <= finer.tolerance


def test_a_longer_horizon_moves_no_value_where_falls_bound_the_basin(benchmark_map):
    """At 4.5 m/s (least-damped rate -0.26 /s) every kick that does not fall
    has settled within 20 s: 30 s gives the same map."""
    longer = recovery("roll-rate", [4.5], max_kick=MAX_KICK, horizon=30.0, tolerance=TOLERANCE)
    base = benchmark_map.frame[benchmark_map.frame.speed == 4.5].reset_index()
    for column in ("recovered_positive", "recovered_negative"):
        diff = (longer.frame[column] - base[column]).abs()
        assert (diff <= longer.tolerance).all(), (longer.frame[column], base[column])


@pytest.mark.slow
def test_the_default_horizon_suffices_at_5_m_per_s():
    """5 m/s (least-damped rate -0.32 /s): 40 s (the default) and 60 s agree."""
    maps = [recovery("roll-rate", [5.0], max_kick=4.0, horizon=h) for h in (40.0, 60.0)]
    assert abs(maps[0].frame.recovered.iloc[0] - maps[1].frame.recovered.iloc[0]) \
        <= maps[0].tolerance


def test_energy_is_conserved_through_a_recovered_run():
    bike = Whipple()
    horizon = 40.0
    t = np.concatenate([[0.0], np.linspace(0.5, horizon, 400)])
    run = kicked_run(bike, 5.0, "roll-rate", 1.0, horizon=horizon, t_eval=t)
    assert classify(run, horizon).recovered
    energy = run.energy()
    # rtol 1e-8 of the map's runs: measured drift 3e-10 of the total
    assert np.abs(energy - energy[0]).max() / energy[0] < 1e-8


def test_a_recovered_kick_below_the_weave_speed_leaves_the_bicycle_faster():
    """Why a map below the weave speed can have gaps: the kick's energy
    (conserved) ends as forward speed once the wobble has died out, and a
    large enough kick carries the benchmark past its weave speed, 4.29 m/s."""
    bike = Whipple()
    run = kicked_run(bike, 4.0, "roll-rate", 2.0, horizon=HORIZON)
    assert classify(run, HORIZON).recovered
    rear_rate = run.y[-1, bike.state_names.index("u_theta_R")]  # rad/s, negative forwards
    assert -rear_rate * bike.parameters.rR > published.characteristic("weave_speed")


def test_a_run_the_model_cannot_continue_is_a_fall():
    """At 0.2 m/s a 0.2 rad/s roll-rate kick topples the bicycle; at roll
    1.36 rad, steer 0.98 rad the reduced mass matrix turns singular before
    the roll limit: the run ends there ('solver stopped'), a fall."""
    bike = Whipple()
    run = kicked_run(bike, 0.2, "roll-rate", 0.2)
    assert "singular" in run.termination.event
    assert not classify(run, 40.0).recovered
    result = scan_sign(bike, 0.2, "roll-rate", +1, 4.0, 0.1)  # the first coarse kick is 0.2
    assert result.recovered <= 0.1 and result.failure.startswith("fell")


def test_the_fall_limit_is_the_models_own():
    assert FALL_ROLL == ROLL_LIMIT


@pytest.mark.parametrize("kwargs, error, needle", [
    ({"kick": "yaw"}, BikemodelsError, "kick"),
    ({"speeds": []}, BikemodelsError, "empty"),
    ({"speeds": [-1.0]}, BikemodelsError, "speeds"),
    ({"max_kick": -1.0}, ParameterError, "max_kick"),
    ({"max_kick": float("nan")}, ParameterError, "max_kick"),
    ({"kick": "roll", "max_kick": 1.5}, ParameterError, "fall limit"),
    ({"horizon": 5.0}, ParameterError, "horizon"),
    ({"rear_crowns": [0.0, -0.1]}, ParameterError, "rcR"),
    ({"front_crowns": [1e308]}, ParameterError, "rcF"),
    ({"workers": 0}, BikemodelsError, "--workers"),
])
def test_bad_input_names_the_parameter(kwargs, error, needle):
    arguments = {"kick": "roll-rate", "speeds": [5.0]} | kwargs
    with pytest.raises(error, match=needle):
        recovery(arguments.pop("kick"), arguments.pop("speeds"), **arguments)


@pytest.mark.slow
def test_a_two_worker_dask_cluster_gives_the_same_map(benchmark_map):
    on_dask = recovery("roll-rate", [3.0, 4.5, 8.0], max_kick=MAX_KICK, horizon=HORIZON,
                       tolerance=TOLERANCE, workers=2)
    assert on_dask.where == "local cluster of 2 workers" and not on_dask.failed
    assert on_dask.frame.equals(benchmark_map.frame)


def test_a_kick_with_no_start_state_is_a_failure_not_a_crash():
    """A 5 m barrel roller rolled 0.7 rad would touch the road 3 m to the
    side: the start pose has no contact solution. That kick is a named
    failure, and the map over it still comes back."""
    bike = Whipple().with_crowns(rear=5.0)
    outcome = kick_outcome(bike, 6.0, "roll", 0.7)
    assert not outcome.recovered and outcome.reason.startswith("no start state")
    assert kick_outcome(bike, 6.0, "roll", 0.3).reason.startswith("fell")
    result = scan_sign(bike, 6.0, "roll", -1, 1.33, 0.01)
    assert result.recovered == 0.0 and result.first_failing <= 0.01
