"""Events located by the integrators, inputs r(t) from tables, and simulations that end.

The test model (codegen/stiff_test.py) has exact answers: with mu = 0 the
oscillator is s = cos t (zeros at pi/2 + k pi); with force = t it is
s = cos t - sin t + t. The Whipple runs check issue 7's falling bicycle.
"""
import numpy as np
import pytest

from bikemodels._native.stiff_test import NativeModel
from bikemodels.errors import ParameterError
from bikemodels.whipple import Whipple
from bikemodels.whipple.model import ROLL_LIMIT

METHODS = ["dp5", "stiff"]
Y0 = np.array([1.0, 0.0, 1.0, 0.0, 0.0])  # s = 1, v = 0, Robertson inert (k = 0)
P0 = np.zeros(4)


@pytest.fixture(scope="module")
def model():
    return NativeModel()


@pytest.mark.parametrize("method", METHODS)
def test_event_function_zeros_are_located(model, method):
    t = np.linspace(0.0, 10.0, 6)  # coarse output: the events are not found by sampling
    _, info = model.integrate(Y0, t, P0, rtol=1e-10, atol=1e-12, method=method,
                              events=[model.event("function", "position")])
    times = np.array([e["time"] for e in info["events"]])
    exact = np.pi / 2 + np.pi * np.arange(len(times))
    assert len(times) == 3  # pi/2, 3pi/2, 5pi/2 < 10 < 7pi/2
    assert np.abs(times - exact).max() < 1e-8  # measured dp5 1e-11, stiff 1e-9
    for e in info["events"]:
        assert abs(e["y"][0]) < 1e-8  # the state at the event is on the zero
    assert info["termination"] is None and len(info["t"]) == len(t)


@pytest.mark.parametrize("method", METHODS)
def test_direction_filters_crossings(model, method):
    rising = model.event("function", "position", direction=+1)
    falling = model.event("state", 0, direction=-1, name="s falls through 0")
    _, info = model.integrate(Y0, [0.0, 10.0], P0, rtol=1e-10, atol=1e-12, method=method,
                              events=[rising, falling])
    names = [e["name"] for e in info["events"]]
    times = np.array([e["time"] for e in info["events"]])
    assert names == ["s falls through 0", "position", "s falls through 0"]
    assert np.abs(times - np.pi * np.array([0.5, 1.5, 2.5])).max() < 1e-8


@pytest.mark.parametrize("method", METHODS)
def test_terminal_event_ends_the_run_there(model, method):
    """The speed v = -sin t rises through zero at t = pi: the run stops there."""
    t = np.linspace(0.0, 10.0, 101)
    y, info = model.integrate(Y0, t, P0, rtol=1e-10, atol=1e-12, method=method,
                              events=[model.event("state", 1, direction=+1, terminal=True,
                                                  name="v rises through 0")])
    end = info["termination"]
    assert end["name"] == "v rises through 0"
    assert end["time"] == pytest.approx(np.pi, abs=1e-8)
    assert info["t"][-1] <= np.pi < info["t"][-1] + 0.1 + 1e-12  # rows up to the event only
    assert len(y) == len(info["t"]) == 32
    assert info["y_stop"][0] == pytest.approx(-1.0, abs=1e-8)  # measured stiff 3e-9
    assert abs(info["y_stop"][1]) < 1e-8


def test_multiplier_and_level_events_on_whipple():
    """A level crossing of a state, located by both integrators, at the same time."""
    bike = Whipple()
    q, u = bike.upright_state(4.0, roll=0.02, roll_rate=0.4)
    y0 = bike.reduced_state(q, u)
    ev = bike.native.event("state", "roll", 0.05, +1, True, name="roll 0.05")
    times = []
    for method in METHODS:
        _, info = bike.native.integrate(y0, [0.0, 3.0], bike.p, q_guess=q, method=method,
                                        rtol=1e-11, atol=1e-13, events=[ev])
        times.append(info["termination"]["time"])
        assert info["y_stop"][bike.state_names.index("roll")] == pytest.approx(0.05, abs=1e-9)
    assert times[0] == pytest.approx(times[1], abs=1e-7)


@pytest.mark.parametrize("method", METHODS)
def test_input_table_is_interpolated_in_c(model, method):
    """force(t) = t from a two-row table: s = cos t - sin t + t exactly."""
    t = np.linspace(0.0, 10.0, 41)
    y, _ = model.integrate(Y0, t, P0, rtol=1e-11, atol=1e-13, method=method,
                           inputs=([0.0, 10.0], [[0.0], [10.0]]))
    exact = np.cos(t) - np.sin(t) + t
    assert np.abs(y[:, 0] - exact).max() < 1e-7  # measured dp5 6e-10, stiff 2e-8


@pytest.mark.parametrize("method", METHODS)
def test_input_kink_is_a_step_boundary(model, method):
    """force = t up to t = 2, then held: the exact solution has a kink in s'''; the
    integrators stop at the breakpoint and keep their accuracy."""
    t = np.linspace(0.0, 6.0, 25)
    y, info = model.integrate(Y0, t, P0, rtol=1e-11, atol=1e-13, method=method,
                              inputs=([0.0, 2.0], [[0.0], [2.0]]))
    s2, v2 = np.cos(2) - np.sin(2) + 2, -np.sin(2) - np.cos(2) + 1
    after = t > 2
    exact = np.where(after, 2 + (s2 - 2) * np.cos(t - 2) + v2 * np.sin(t - 2),
                     np.cos(t) - np.sin(t) + t)
    assert np.abs(y[:, 0] - exact).max() < 1e-7


def test_ode_function_sees_the_same_input_table(model):
    """scipy driving ode_function(inputs=...) solves the same forced problem."""
    from scipy.integrate import solve_ivp

    f = model.ode_function(P0, inputs=([0.0, 10.0], [[0.0], [10.0]]))
    t = np.linspace(0.0, 10.0, 21)
    sol = solve_ivp(f, (0, 10), Y0, method="DOP853", rtol=1e-12, atol=1e-13, t_eval=t)
    assert np.abs(sol.y[0] - (np.cos(t) - np.sin(t) + t)).max() < 1e-8


def test_bad_inputs_and_events_are_refused(model):
    with pytest.raises(ValueError, match="strictly increasing"):
        model.integrate(Y0, [0.0, 1.0], P0, inputs=([0.0, 1.0, 1.0], [[0.0], [1.0], [2.0]]))
    with pytest.raises(ValueError, match="inputs table must have shape"):
        model.integrate(Y0, [0.0, 1.0], P0, inputs=([0.0, 1.0], [[0.0, 1.0]]))
    with pytest.raises(ValueError, match="finite"):
        model.integrate(Y0, [0.0, 1.0], P0, inputs=([0.0, 1.0], [[0.0], [np.nan]]))
    with pytest.raises(ValueError, match="no function named"):
        model.event("function", "nothing")
    with pytest.raises(ValueError, match="direction"):
        model.event("state", 0, direction=2)
    with pytest.raises(ValueError, match="method"):
        model.integrate(Y0, [0.0, 1.0], P0, method="euler")


def test_falling_bicycle_ends_at_front_wheel_lift_off():
    """Issue 7: the slow bicycle falls; the run ends where the front normal force
    reaches zero (the ground would have to pull), not with an exception."""
    bike = Whipple()
    sim = bike.simulate(10, speed=1.0, roll=0.01)
    assert sim.termination is not None
    assert sim.termination.event == "front wheel normal force zero"
    assert 1.0 < sim.termination.time < 10.0
    assert sim.t[-1] == sim.termination.time
    forces = sim.to_dataframe()
    assert abs(forces.front_normal.iloc[-1]) < 1e-6  # zero at the located instant
    assert (forces.front_normal.iloc[:-1] > 0).all()  # and positive before it
    stiff = bike.simulate(10, speed=1.0, roll=0.01, method="stiff")
    assert stiff.termination.event == sim.termination.event
    assert stiff.termination.time == pytest.approx(sim.termination.time, abs=1e-4)


@pytest.mark.parametrize("nudge", [0.0, 1e-14, 1e-13])
def test_falling_bicycle_ends_with_a_termination_never_an_exception(nudge):
    """The falling bicycle's steer swings past 90 degrees, near a pose where the
    reduced mass matrix is singular: a 1e-14 rad change of the initial roll
    decides whether DP5's steps land in that pose (measured: 1e-14 does). The
    run then ends at the last state reached with a termination saying so (the
    documented behaviour), or at the lift-off event; it never raises."""
    sim = Whipple().simulate(10, speed=1.0, roll=0.01 + nudge)
    assert sim.termination is not None
    assert (sim.termination.event == "front wheel normal force zero"
            or sim.termination.event.startswith("solver stopped: "))
    assert np.all(np.isfinite(sim.q)) and sim.t[-1] <= sim.termination.time


def test_roll_limit_ends_the_run():
    bike = Whipple()
    sim = bike.simulate(10, speed=2.0, roll=0.05, roll_limit=0.3)
    roll = sim.y[-1, bike.state_names.index("roll")]
    side = "+" if roll > 0 else "-"  # it falls to one side or the other
    assert sim.termination.event == f"roll passed {side}0.3 rad"
    assert abs(roll) == pytest.approx(0.3, abs=1e-9)
    assert np.abs(sim.y[:-1, bike.state_names.index("roll")]).max() < 0.3


def test_full_run_has_no_termination():
    sim = Whipple().simulate(1.0, speed=5.0, roll=0.01)
    assert sim.termination is None and sim.t[-1] == 1.0 and len(sim.t) == 101


def test_user_event_terminates():
    bike = Whipple()
    sim = bike.simulate(5.0, speed=5.0, roll_rate=0.3,
                        events=[("state", "steer", -0.01, -1, True, "steer -0.01")])
    assert sim.termination.event == "steer -0.01"
    assert sim.q[-1, bike._index("steer")] == pytest.approx(-0.01, abs=1e-9)


@pytest.mark.parametrize("roll", [1.6, 2.0, -1.5, float("nan")])
def test_roll_outside_the_limit_is_refused(roll):
    bike = Whipple()
    with pytest.raises(ParameterError, match="roll.*-1.4, 1.4"):
        bike.upright_state(1.0, roll=roll)
    with pytest.raises(ParameterError, match="roll"):
        bike.simulate(1.0, roll=roll)
    assert ROLL_LIMIT == 1.4


def test_fixed_step_plant_follows_the_variable_step_run():
    """The ROS2 plant at 1 ms tracks the tight DP5 solution (error ~ dt^2)."""
    bike = Whipple().with_crowns(rear=0.3)
    q, u = bike.upright_state(4.0, roll=0.05, roll_rate=0.3)
    y0 = bike.reduced_state(q, u)
    t = np.linspace(0.0, 1.0, 11)
    ref, _ = bike.native.integrate(y0, t, bike.p, q_guess=q, rtol=1e-12, atol=1e-13)
    errors = []
    for dt in (2e-3, 1e-3):
        plant = bike.native.plant(y0, bike.p, q_guess=q)
        rows = [plant.y]
        for k in range(1, len(t)):
            while plant.t < t[k] - 1e-12:
                plant.step(dt)
            rows.append(plant.y)
        errors.append(np.abs(np.array(rows) - ref).max())
    assert errors[1] < 2e-4  # measured 7.9e-5 (rad, rad/s; wheel angles ~10 rad) over 1 s
    assert 3.5 < errors[0] / errors[1] < 4.6  # second order: measured 4.03
    # the plant's constraint forces are the model's at its state
    lam = bike.native.state_derivative(plant.y, bike.p, q_guess=plant.q)[3]
    assert np.allclose(plant.lam, lam, rtol=1e-12, atol=1e-9)
