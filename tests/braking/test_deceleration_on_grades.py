"""Every deceleration output against the speeds it is the rate of, on level,
uphill and downhill roads: the ``slope`` parameter (the whole road tilted)
and a ramp road profile (a level run-in, then 5 % up or down).

The reference is kinematic, not Newton's: the combined centre of mass's
speed along the road frame's x is d(com_x)/dq . u (a central difference of
the generated ``points`` output along u, exact to ~1e-9), and its rate is
differenced in time. In the steady part of the braking (pressure held, the
body at rest relative to the road) that is also -d(vehicle_speed)/dt.
"""
import math

import numpy as np
import pytest

from bikemodels.braking import BrakingModel, Manoeuvre, RoadProfile, run, trapezoid
from bikemodels.braking import manoeuvre as manoeuvre_module
from bikemodels.braking import signals as signals_module

KMH = 1 / 3.6
BAR = 1e5
GRADE = 0.05  # 5 %
SLOPE = math.atan(GRADE)  # rad, the slope parameter (positive uphill)
RUN_IN = 2.5  # m of level road before a ramp profile (steady rolling starts level)


def _ramp(grade):
    """Level up to RUN_IN, a 2 m transition, then ``grade`` (dz/dx) to 30 m (the heights stay within road.MAX_HEIGHT)."""
    x = np.concatenate([[-5.0, 0.0, RUN_IN], np.arange(RUN_IN + 2.0, 30.0, 2.0)])
    z = np.concatenate([[0.0, 0.0, 0.0], grade * (x[3:] - RUN_IN - 1.0)])
    return RoadProfile.from_points(x, z, name=f"ramp {grade:+.0%}")


def _manoeuvre(rate, level, hold, free_roll):
    return Manoeuvre(20 * KMH, trapezoid(rate * BAR, level * BAR, hold), free_roll=free_roll,
                     sample_rate=2000)


# name: (slope parameter, road, free roll [s]): on the ramps braking starts
# 1.2 s after the start of rolling, the rear hub 6.7 m along, both hubs past
# the transition (which ends at RUN_IN + 2 m)
CASES = {
    "level": (0.0, None, 0.1),
    "uphill slope": (SLOPE, None, 0.1),
    "downhill slope": (-SLOPE, None, 0.1),
    "uphill ramp": (0.0, _ramp(GRADE), 1.2),
    "downhill ramp": (0.0, _ramp(-GRADE), 1.2),
}


def _model(case):
    slope, road, free_roll = CASES[case]
    return BrakingModel.for_rider("test_rider", grip="good", road=road, slope=slope), free_roll


def _com_speed(model, man, res):
    """Speed of the combined centre of mass along the road frame's x at each row."""
    inputs = signals_module.input_function(
        *manoeuvre_module._input_table(man, -max(man.free_roll, 1e-3)))
    times = res.signals.time.to_numpy()
    q, u, x, _ = signals_module.full_states(model, res.states, inputs.rows(times),
                                            res.equilibrium.q)
    com_x = model.native.output_slots("points")["com_x"]
    h = 1e-6
    ahead = model.native.evaluate_rows("points", q + h * u, u, model.p, x=x)[:, com_x]
    behind = model.native.evaluate_rows("points", q - h * u, u, model.p, x=x)[:, com_x]
    return times, (ahead - behind) / (2 * h)


# 50 bar reached at 300 bar/s and held 1 s: no lift-off, no lock; the
# rider's lightly damped 2-4 Hz modes ring through the first 0.5 s
HELD = (300, 50, 1.0)
STEADY = (0.5, 1.0)  # s, the window of nearly steady braking


@pytest.fixture(scope="module", params=list(CASES))
def held_braking(request):
    model, free_roll = _model(request.param)
    man = _manoeuvre(*HELD, free_roll)
    res = run(model, man)
    return request.param, model, man, res


def test_deceleration_is_the_rate_of_the_com_speed(held_braking):
    case, model, man, res = held_braking
    times, v_com = _com_speed(model, man, res)
    rate = -np.gradient(v_com, times)
    braking = (times > 0.01) & (times < times[-1] - 0.01)
    decel = res.signals.deceleration.to_numpy()
    error = np.max(np.abs(decel[braking] - rate[braking]))
    assert error < 0.01, (case, error)  # m/s^2 against ~3 m/s^2
    # the summary's peak is the signal's
    assert res.summary["peak_deceleration"] == pytest.approx(
        np.max(rate[times >= 0.01]), abs=0.01)


def test_steady_deceleration_is_the_rate_of_the_vehicle_speed(held_braking):
    case, model, man, res = held_braking
    df = res.signals
    hold = (df.time > STEADY[0]) & (df.time < STEADY[1])
    slope_fit = np.polyfit(df.time[hold], df.vehicle_speed[hold], 1)[0]
    # the hub still moves against the COM with the rider's ringing: measured
    # 0.3-0.7 % (the sign error of g sin(slope) was 25 % on 5 %)
    assert df.deceleration[hold].mean() == pytest.approx(-slope_fit, rel=0.015), case


def _steady(case):
    model, free_roll = _model(case)
    df = run(model, _manoeuvre(*HELD, free_roll)).signals
    return model, df.deceleration[(df.time > STEADY[0]) & (df.time < STEADY[1])].mean()


def test_uphill_decelerates_by_g_sin_slope_more_downhill_less():
    # the same pressure gives the same brake torque (it does not depend on
    # the load), so the road's g sin(slope) adds to the deceleration, shared
    # with the wheels' spin inertia: m / (m + (I_R + I_F) / R0^2) of it
    model, level = _steady("level")
    v = model.parameters.values
    share = model.total_mass / (model.total_mass + (v["I_wheel_R"] + v["I_wheel_F"]) / v["R0"] ** 2)
    for case, sign in (("uphill slope", 1), ("downhill slope", -1)):
        _, graded = _steady(case)
        # measured 0.4779 and -0.4789 against +-0.4804 m/s^2 (g sin(slope) 0.4899)
        assert graded - level == pytest.approx(sign * v["g"] * math.sin(SLOPE) * share,
                                               rel=0.01), case


@pytest.mark.parametrize("case", list(CASES))
def test_liftoff_deceleration_is_the_rate_of_the_com_speed(case):
    model, free_roll = _model(case)
    man = _manoeuvre(700, 100, 0.4, free_roll)
    res = run(model, man)
    lift = res.events["rear_liftoff"]
    # on the downhill ramp the lifting rear hub still descends: the event is
    # told from a landing by the hub's speed normal to the road, not u_z
    assert lift is not None, case
    times, v_com = _com_speed(model, man, res)
    rate = np.interp(lift["time"], times, -np.gradient(v_com, times))
    assert lift["deceleration"] == pytest.approx(rate, abs=0.02), case


@pytest.mark.parametrize("case", ["level", "uphill slope", "downhill slope"])
def test_rear_unloads_at_the_graded_moment_balance(case):
    # slowly rising pressure: at N_r = 0 (the first sample with the rear tyre
    # clear) the deceleration along the road is g cos(slope) c(t) / h(t)
    # + g sin(slope) of the COM then; the static equilibrium's prediction
    # (summary nose_over_deceleration_quasi_static) says the same at rest
    model, free_roll = _model(case)
    res = run(model, Manoeuvre(40 * KMH, trapezoid(30 * BAR, 200 * BAR, 0.0),
                               free_roll=free_roll, rtol=1e-7))
    df = res.signals
    k = int(np.argmax(df.rear_lift_height.to_numpy() > 0.0))
    assert k > 0, case
    v = model.parameters.values
    g, slope = v["g"], v["slope"]
    moment_balance = (g * math.cos(slope) * df.com_behind_front_contact[k] / df.com_height[k]
                      + g * math.sin(slope))
    # measured 5.94 / 6.42 / 5.45 against 6.00 / 6.49 / 5.51 m/s^2 (level, up, down):
    # -1.1 % each (pitch acceleration, wheel spin-down)
    assert df.deceleration[k] == pytest.approx(moment_balance, rel=0.02), case
    # the static prediction lies 10 % above, as on the level road (the fork
    # dives, the rider slides forward: test_manoeuvre.py): 6.60 / 7.08 / 6.10
    static = res.summary["nose_over_deceleration_quasi_static"]
    assert 0.85 * static < df.deceleration[k] < static, (case, df.deceleration[k], static)
