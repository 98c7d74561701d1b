"""The compiled Dormand-Prince 5(4) integrator on a problem with a known solution.

A bicycle perturbed by 1e-6 rad from upright running at 5 m/s (stable
there) follows the linear equations x' = A x to within (1e-6)^2 relative,
and their solution expm(A t) x0 is exact: so the error of
``Whipple.native.integrate`` against it is the integrator's own. With
step-size control the global error of a 5th-order method falls like
steps^-5 as the tolerance shrinks; a wrong coefficient anywhere in the
tableau, the error weights or the dense output breaks that.
"""
import numpy as np
import pytest
from scipy.linalg import expm

from bikemodels.whipple import Whipple

AMPLITUDE = 1e-6
SPEED = 5.0
DURATION = 2.0
TOLERANCES = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10]


@pytest.fixture(scope="module")
def runs():
    bike = Whipple()
    A = bike.linear_matrices().state_matrix(SPEED)
    x0 = AMPLITUDE * np.array([1.0, -0.5, 0.3, 2.0])  # roll, steer, their rates
    q0, u0 = bike.upright_state(SPEED, roll=x0[0], steer=x0[1], roll_rate=x0[2],
                                steer_rate=x0[3])
    y0 = bike.reduced_state(q0, u0)
    lateral = [bike.state_names.index(n) for n in ("roll", "steer", "u_roll", "u_steer")]
    times = np.linspace(0.0, DURATION, 41)
    exact = np.array([expm(A * t) @ x0 for t in times])
    out = []
    for tol in TOLERANCES:
        # the end point is a step end; the 50 ms grid comes from the dense output
        end, info = bike.native.integrate(y0, [0.0, DURATION], bike.p, q_guess=q0,
                                          rtol=tol, atol=tol * AMPLITUDE)
        dense, _ = bike.native.integrate(y0, times, bike.p, q_guess=q0, rtol=tol,
                                         atol=tol * AMPLITUDE)
        out.append({"tol": tol, "steps": info["steps"],
                    "end": np.abs(end[-1, lateral] - exact[-1]).max() / AMPLITUDE,
                    "dense": np.abs(dense[:, lateral] - exact).max() / AMPLITUDE})
    return out


def _observed_order(runs, key):
    """-slope of log(error) against log(steps)."""
    steps = np.log([r["steps"] for r in runs])
    return -np.polyfit(steps, np.log([r[key] for r in runs]), 1)[0]


def test_observed_order_is_five(runs):
    """Measured 5.3 at the step ends (tol 1e-6..1e-10)."""
    order = _observed_order(runs, "end")
    assert 4.7 < order < 5.9, [(r["steps"], r["end"]) for r in runs]


def test_dense_output_keeps_the_order(runs):
    """Measured 5.6 on the 50 ms output grid (interpolated inside steps)."""
    order = _observed_order(runs, "dense")
    assert 4.7 < order < 6.2, [(r["steps"], r["dense"]) for r in runs]


def test_error_is_proportional_to_the_tolerance(runs):
    """Global error / tolerance: measured 1.8-3.2 at the step ends, 6.9-7.6
    on the dense output; a factor 3 above that fails."""
    end = [r["end"] / r["tol"] for r in runs]
    dense = [r["dense"] / r["tol"] for r in runs]
    assert max(end) < 10 and max(dense) < 25, (end, dense)


def test_step_count_grows_like_tolerance_to_the_minus_one_fifth(runs):
    """Steps 44 .. 225 over four decades: factor 10^(4/5) = 6.3 for order 5 (measured 5.1)."""
    growth = runs[-1]["steps"] / runs[0]["steps"]
    assert 3.5 < growth < 8.0, [r["steps"] for r in runs]
