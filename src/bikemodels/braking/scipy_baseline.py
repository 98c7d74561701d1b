"""The braking run by scipy's Radau, BDF or LSODA on the native right-hand side.

An independent integrator beside CVODE (``braking.run(model, manoeuvre,
method="Radau")``): one Python call per right-hand side and per event
function, the run split at the input's breakpoints; the tests and
bench/bench_braking.py check the native run against it.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import ParameterError
from .manoeuvre import Trajectory


class _Rhs:
    """y' of the reduced ODE with time-dependent inputs; counts evaluations
    and keeps the last full coordinates as the next projection's warm start."""

    def __init__(self, model, inputs, q_guess):
        self.model, self.inputs = model, inputs
        self.q = np.array(q_guess)
        self.calls = 0
        self.p = model.p

    def __call__(self, t, y):
        self.calls += 1
        ydot, q, _, _ = self.model.native.state_derivative(y, self.p, self.inputs(t), self.q)
        self.q = q
        return ydot


def _event_functions(model, plan, rhs):
    """solve_ivp's event callables for the plan's events."""
    nat, p = model.native, model.p
    slots = nat.output_slots("events")

    def make(event):
        if event.kind == "state":
            index = model.state_names.index(event.target)

            def f(t, y):
                return y[index] - event.level
        else:
            index = slots[event.target]

            def f(t, y):
                _, q, u, _ = nat.state_derivative(y, p, plan.inputs(t), rhs.q)
                x = y[len(y) - model.n_x:]
                return (nat.evaluate("events", q=q, u=u, x=x, r=plan.inputs(t), p=p)[index]
                        - event.level)
        f.direction, f.terminal, f.__name__ = event.direction, event.terminal, event.name
        return f

    return [make(event) for event in plan.events]


def integrate(model, plan, method, y0, q0) -> Trajectory:
    """The plan integrated by scipy's ``method``, restarted at each input
    breakpoint; the rows at the sample times from its dense output (the
    bench's baseline to the native CVODE run).

    Parameters
    ----------
    model : BrakingModel
        The model (its native right-hand side).
    plan : object
        The manoeuvre's integration plan (inputs and their breakpoints, sample
        times [s], events, rtol, atol, max_step), as ``manoeuvre`` builds it.
    method : str
        ``solve_ivp``'s method: "Radau", "BDF" or "LSODA".
    y0 : numpy.ndarray
        The reduced state at the start of rolling.
    q0 : numpy.ndarray
        The full coordinates there (the projections' warm start).

    Returns
    -------
    Trajectory
        The rows at the sample times up to the end, the events found, why it
        ended and the counts (steps, right-hand sides, Jacobians).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``manoeuvre`` when the integration fails (the time and
        scipy's message).
    """
    rhs = _Rhs(model, plan.inputs, q0)
    events = _event_functions(model, plan, rhs)
    cuts = sorted({t for t in plan.input_times if plan.t_roll < t < plan.t_end} | {plan.t_end})
    y, t0 = np.array(y0), plan.t_roll
    found, sols, ended = [], [], "input ended"
    steps = 0
    for t1 in cuts:
        sol = solve_ivp(rhs, (t0, t1), y, method=method, rtol=plan.rtol, atol=plan.atol,
                        events=events, dense_output=True, max_step=plan.max_step or np.inf)
        if sol.status < 0:
            raise ParameterError("manoeuvre", f"integration failed at t = {sol.t[-1]:.4f} s: "
                                              f"{sol.message}")
        steps += len(sol.t) - 1
        sols.append(sol)
        for e, ts, ys in zip(events, sol.t_events, sol.y_events):
            found += [(e.__name__, float(t), yy) for t, yy in zip(ts, ys)]
        y, t0 = sol.y[:, -1], float(sol.t[-1])
        if sol.status == 1:
            ended = next(e.__name__ for e, ts in zip(events, sol.t_events)
                         if e.terminal and len(ts))
            break
    found.sort(key=lambda item: item[1])
    times = plan.samples[plan.samples <= t0 + 1e-12]
    if times[-1] < t0 - 1e-12:
        times = np.append(times, t0)
    Y = np.empty((times.size, y.size))
    for k, t in enumerate(times):
        sol = next(s for s in sols if s.t[0] - 1e-12 <= t <= s.t[-1] + 1e-12)
        Y[k] = sol.sol(t)
    # no warm start per row: the rows are projected in a chain from q0
    return Trajectory(times, Y, q0, found, ended,
                      {"steps": steps, "rhs_evaluations": rhs.calls,
                       "jacobians": sum(s.njev for s in sols)})
