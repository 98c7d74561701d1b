"""Optimisation of crown radii by IPOPT: against a brute-force sweep, statuses, bad input.

Oracles: the sweep (native linearisation + exact Hurwitz speeds, themselves
held equal to the eigenvalue route in test_hurwitz.py) on a fine grid, and
the eigenvalue route at the optimum.
"""
import numpy as np
import pytest

from bikemodels.errors import ParameterError
from bikemodels.whipple.optimize import optimize
from bikemodels.whipple.sweep import sweep

BOX = {"rcR": (0.0, 0.3), "rcF": (0.0, 0.2)}
D_R, D_F = 0.01, 0.005  # brute-force grid spacing [m]


@pytest.fixture(scope="module")
def brute():
    """31 x 41 grid over BOX, speeds 0-10 m/s."""
    axes = {"rcR": np.linspace(0, 0.3, 31), "rcF": np.linspace(0, 0.2, 41)}
    return sweep(axes, np.linspace(0.0, 10.0, 101)).frame


def _check_bounds(res):
    """Inside the bounds, or on one with the multiplier sign of the casadi
    convention (lower bound <= 0, upper >= 0: moving the bound outwards helps)."""
    for name, value in res.optimum.items():
        lo, hi = BOX[name]
        assert lo <= value <= hi
        for side, bound in (("lower", lo), ("upper", hi)):
            if abs(value - bound) < 1e-9:
                key = f"{name} {side} bound"
                assert key in res.multipliers, key
                lam = res.multipliers[key]["multiplier"]
                assert (lam < 0) if side == "lower" else (lam > 0)
                # and the sensitivity says widening the box improves the objective
                assert res.multipliers[key]["sensitivity"] * (1 if side == "upper" else -1) * \
                    (-1 if res.objective_name.startswith("min") else 1) > 0


def _near_best(res, best_row):
    assert abs(res.optimum["rcR"] - best_row["rcR"]) <= D_R + 1e-12
    assert abs(res.optimum["rcF"] - best_row["rcF"]) <= D_F + 1e-12


def test_min_weave_speed_with_capsize_constraint_beats_the_grid(brute):
    res = optimize("min-weave-speed", BOX, ["capsize_speed>=6"])
    assert res.status == "converged"
    ok = brute["capsize_speed"].isna() | (brute["capsize_speed"] >= 6.0)
    feasible = brute[ok & brute["weave_speed"].notna()]
    best = feasible.loc[feasible["weave_speed"].idxmin()]
    assert res.objective <= best["weave_speed"] + 1e-9
    # the optimum is on the constraint's curve, which cuts the grid: the best
    # feasible grid point can sit several cells away along it, so compare
    # values: the grid can miss the optimum by at most the change of the weave
    # speed across one cell around the optimum
    w = brute.pivot(index="rcR", columns="rcF", values="weave_speed").to_numpy()
    i = int(round(res.optimum["rcR"] / D_R)); j = int(round(res.optimum["rcF"] / D_F))
    cell = w[max(i - 1, 0):i + 2, max(j - 1, 0):j + 2]
    assert best["weave_speed"] - res.objective <= np.nanmax(cell) - np.nanmin(cell)
    assert res.optimum["rcR"] == pytest.approx(BOX["rcR"][1], abs=1e-9)
    _check_bounds(res)
    # the eigenvalue route at the optimum: constraint held, objective as solved
    assert res.capsize_speed is None or res.capsize_speed >= 6.0 - 1e-9
    assert res.checks["weave_speed_difference"] < 1e-6
    assert "capsize_speed>=6" in res.multipliers  # active at the optimum
    assert len(res.starts) == 4


def test_max_stable_range_beats_the_grid(brute):
    res = optimize("max-stable-range:10", BOX)
    assert res.status == "converged"
    best = brute.loc[brute["stable_width"].idxmax()]
    assert res.objective >= best["stable_width"] - 1e-9
    _near_best(res, best)
    _check_bounds(res)
    assert res.checks["stable_range_difference"] < 1e-6


def test_max_margin_matches_eigenvalue_scan():
    res = optimize("max-margin:4:6", BOX)
    assert res.status == "converged"
    # sigma from the sampled Hurwitz conditions equals the worst largest real
    # part of a 1001-speed eigenvalue scan of the band (after exchange)
    assert res.checks["margin_difference"] < 1e-6
    # and no grid point of the box does better
    grid = sweep({"rcR": np.linspace(0, 0.3, 16), "rcF": np.linspace(0, 0.2, 21)},
                 np.linspace(4.0, 6.0, 201)).frame
    assert res.objective >= -grid["max_real"].min() - 1e-6


def test_infeasible_is_reported():
    res = optimize("min-weave-speed", {"rcR": (0.0, 0.05), "rcF": (0.0, 0.01)},
                   ["weave_speed<=2"])
    assert res.status == "infeasible" and res.objective is None
    assert "Infeasible" in res.reason


def test_failed_carries_ipopt_reason():
    res = optimize("min-weave-speed", BOX, max_iter=1)
    assert res.status == "failed" and res.reason == "Maximum_Iterations_Exceeded"


@pytest.mark.parametrize("vary, what", [
    ({"rcR": (0.0, 40.0)}, "rcR"),            # crown > 100 x wheel radius at the corner
    ({"mR": (-1.0, 2.0)}, "mR"),              # non-positive mass
    ({"IRyy": (0.1, 0.3)}, "IRyy"),           # wheel inertia triangle inequality (IRxx 0.0603)
    ({"rcR": (0.2, 0.1)}, "rcR"),             # lower > upper
    ({"nosuch": (0.0, 1.0)}, "nosuch"),
])
def test_ill_defined_bounds_refused_before_the_solver(monkeypatch, vary, what):
    import casadi

    def no_solver(*a, **k):
        raise AssertionError("the solver was started")
    monkeypatch.setattr(casadi, "nlpsol", no_solver)
    with pytest.raises(ParameterError) as err:
        optimize("min-weave-speed", vary)
    assert err.value.parameter == what


@pytest.mark.parametrize("args, kwargs", [
    (("min-weave-speed", 5), {}), (("min-weave-speed", {"rcR": (0, "x")}), {}),
    (("min-weave-speed", {"rcR": 5}), {}), ((5, {"rcR": (0, 0.3)}), {}),
    (("min-weave-speed", {"rcR": (0, 0.3)}), {"constraints": "capsize_speed>=6"}),
    (("min-weave-speed", {"rcR": (0, 0.3)}), {"constraints": [6]}),
    (("min-weave-speed", {"rcR": (0, 0.3)}), {"max_iter": 0}),
    (("min-weave-speed", {"rcR": (0, 0.3)}), {"parameters": "benchmark"}),
    (("max-stable-range:1e308", {"rcR": (0, 0.3)}), {}),
    (("min-weave-speed", {"rcR": (0, 0.3)}), {"constraints": ["capsize_speed>=1e308"]}),
])
def test_api_refuses_with_a_named_error(args, kwargs):
    """One BikemodelsError, before IPOPT (was: TypeError, ValueError, OverflowError)."""
    from bikemodels.errors import BikemodelsError
    with pytest.raises(BikemodelsError):
        optimize(*args, **kwargs)


@pytest.mark.parametrize("make", [
    lambda o: o.Objective("max-margin", (0.0, 1e308)), lambda o: o.Objective("fastest"),
    lambda o: o.Constraint("capsize_speed", ">=", 1e308), lambda o: o.Constraint("speed", ">=", 6.0),
    lambda o: o.Constraint("weave_speed", "==", 6.0),
])
def test_objectives_and_constraints_made_directly_are_bounded_too(make):
    from bikemodels.errors import BikemodelsError
    from bikemodels.whipple import optimize as module
    with pytest.raises(BikemodelsError):
        make(module)
