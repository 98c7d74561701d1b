"""First-order states x' = g(q, u, x, r) beside q' = u, through spec, C, CasADi and solver.

The generated test model (codegen/stiff_test.py): a Van der Pol oscillator as
the mechanics and Robertson's kinetics as three first-order states.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bikemodels._native.stiff_test import NativeModel

ROBERTSON = (0.04, 3e7, 1e4)


def robertson(x, k1, k2, k3):
    a, b, c = x
    return np.array([-k1 * a + k3 * b * c, k1 * a - k3 * b * c - k2 * b * b, k2 * b * b])


def reference_rhs(y, mu, k, force=0.0):
    """y = [s, v, a, b, c] written out by hand (independent of the generator)."""
    s, v = y[0], y[1]
    return np.concatenate([[v, mu * (1 - s * s) * v - s + force], robertson(y[2:], *k)])


@pytest.fixture(scope="module")
def model():
    return NativeModel()


def test_manifest_declares_the_states(model):
    sizes = model.manifest["sizes"]
    assert sizes["n_x"] == 3 and model.n_x == 3 and model.n_y == 5
    assert [s["name"] for s in model.manifest["states"]] == ["a", "b", "c"]
    assert model.state_names == ["s", "s", "a", "b", "c"]  # q, u (same name), x
    assert model.event_names == ["position"]
    assert model.manifest["functions"]["eom"]["arguments"] == ["q", "u", "x", "r", "p"]


def test_state_derivative_carries_the_states(model):
    rng = np.random.default_rng(3)
    p = np.array([2.5, *ROBERTSON])
    Y = rng.uniform(-1, 1, (50, 5))
    force = 0.7
    ydot = model.state_derivative(Y, p, r=[force])[0]
    want = np.array([reference_rhs(y, 2.5, ROBERTSON, force) for y in Y])
    assert np.abs(ydot - want).max() <= 1e-15 * np.abs(want).max() * 10  # rounding only


def test_outputs_and_events_see_the_states(model):
    p = np.array([0.0, *ROBERTSON])
    x = np.array([0.2, 0.3, 0.5])
    total = model.evaluate_rows("robertson_total", [0.1], [0.0], p, x=x)
    assert total[0, 0] == pytest.approx(1.0, abs=1e-15)
    assert model.evaluate("events", q=[-0.25], p=p, x=x)[0] == -0.25
    udot, lam, xdot = model.accelerations([0.5], [0.1], p, r=[0.0], x=x, rates=True)
    assert lam.shape == (0,)
    assert np.allclose(xdot, robertson(x, *ROBERTSON), rtol=1e-15, atol=0)


def test_outputs_see_the_inputs(model):
    """Extra outputs take (q, u, x, r, p): r one row for all, or one row per state."""
    p = np.zeros(4)
    v = np.array([[0.5], [2.0], [-1.0]])
    shared = model.evaluate_rows("power", np.zeros((3, 1)), v, p, r=[3.0])
    per_row = model.evaluate_rows("power", np.zeros((3, 1)), v, p, r=[[1.0], [2.0], [4.0]])
    assert np.array_equal(shared[:, 0], 3.0 * v[:, 0])
    assert np.array_equal(per_row[:, 0], np.array([0.5, 4.0, -4.0]))
    with pytest.raises(ValueError, match="r has 2 rows"):
        model.evaluate_rows("power", np.zeros((3, 1)), v, p, r=[[1.0], [2.0]])


def test_casadi_takes_x(model):
    from bikemodels.casadi_functions import casadi_functions

    f = casadi_functions("stiff_test")["eom"]
    assert [f.name_in(i) for i in range(f.n_in())] == ["q", "u", "x", "r", "p"]
    p = np.array([1.5, *ROBERTSON])
    args = dict(q=[0.3], u=[-0.2], x=[0.9, 1e-5, 0.1], r=[0.4], p=p)
    ca_out = np.array(f(*[args[f.name_in(i)] for i in range(f.n_in())])).ravel()
    c_out = model.evaluate("eom", args["q"], args["u"], args["r"], p, x=args["x"])
    assert np.abs(ca_out - c_out).max() <= 1e-15 * np.abs(c_out).max()


def test_dp5_integrates_the_states(model):
    """Mild (non-stiff) rates: the compiled DP5 agrees with scipy on the hand-written RHS."""
    k = (0.5, 2.0, 1.0)
    p = np.array([0.3, *k])
    y0 = np.array([1.0, 0.0, 1.0, 0.0, 0.0])
    t = np.linspace(0.0, 5.0, 11)
    y, _ = model.integrate(y0, t, p, rtol=1e-11, atol=1e-13)
    ref = solve_ivp(lambda _, y: reference_rhs(y, 0.3, k), (0, 5), y0, method="DOP853",
                    t_eval=t, rtol=1e-13, atol=1e-14)
    assert np.abs(y - ref.y.T).max() < 1e-9
    assert np.abs(y[:, 2:].sum(axis=1) - 1.0).max() < 1e-12  # a + b + c conserved
