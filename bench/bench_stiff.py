"""Stiff integration: our compiled CVODE against scipy's Radau, BDF and LSODA.

Every run drives the SAME native right-hand side (the generated test model
codegen/stiff_test.py: Van der Pol mu = 1e3 as the mechanics, Robertson's
kinetics as first-order states), at the same tolerances, side by side in
one process: ours calls it from C inside SUNDIALS CVODE (no Python per
evaluation); scipy calls it through ``NativeModel.ode_function`` (one Python
call per evaluation, its own Jacobian by finite differences). Reported:
best wall time, right-hand-side evaluations (all, including those for
Jacobians and events), steps, and the error against a reference (scipy
Radau at rtol 1e-12 with the exact Jacobian of the hand-written equations).

Then the fixed-step plant (ROS2, Plant.step): cost per step on the test
model and on the Whipple bicycle, against one right-hand side.

    .venv/bin/python -m bench.bench_stiff   (after make install)
"""
from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from bench.installed import require_installed_package
from bench.machine import banner
from bench.tables import ratio, table
from bench.timing import interleaved_best, timed_rounds

# bikemodels is imported in the functions, after main() has checked it is installed.

ROBERTSON = (0.04, 3e7, 1e4)
MU = 1e3


def robertson(_, y):
    a, b, c = y
    k1, k2, k3 = ROBERTSON
    return [-k1 * a + k3 * b * c, k1 * a - k3 * b * c - k2 * b * b, k2 * b * b]


def robertson_jac(_, y):
    a, b, c = y
    k1, k2, k3 = ROBERTSON
    return [[-k1, k3 * c, k3 * b], [k1, -k3 * c - 2 * k2 * b, -k3 * b], [0, 2 * k2 * b, 0]]


def vdp(_, y):
    return [y[1], MU * (1 - y[0] ** 2) * y[1] - y[0]]


def vdp_jac(_, y):
    return [[0, 1], [-2 * MU * y[0] * y[1] - 1, MU * (1 - y[0] ** 2)]]


PROBLEMS = {
    # name: (p, y0, t_end, rtol, atol, reference rhs, jac, reference y0, columns compared)
    "Robertson to t = 4e4 s (3 stiff states)": (
        np.array([0.0, *ROBERTSON]), np.array([0.0, 0.0, 1.0, 0.0, 0.0]), 4e4, 1e-8, 1e-14,
        robertson, robertson_jac, [1.0, 0.0, 0.0], slice(2, 5)),
    "Van der Pol mu = 1e3 to t = 3000 s": (
        np.array([MU, 0.0, 0.0, 0.0]), np.array([2.0, 0.0, 1.0, 0.0, 0.0]), 3000.0, 1e-8, 1e-10,
        vdp, vdp_jac, [2.0, 0.0], slice(0, 2)),
}


def stiff_table(model, name, spec):
    p, y0, t_end, rtol, atol, ref_f, ref_jac, ref_y0, cols = spec
    t_eval = np.linspace(0.0, t_end, 41)
    ref = solve_ivp(ref_f, (0, t_end), ref_y0, method="Radau", rtol=1e-12, atol=atol * 1e-4,
                    t_eval=t_eval, jac=ref_jac).y.T
    scale = np.maximum(np.abs(ref).max(axis=0), 1e-300)

    def ours():
        y, info = model.integrate(y0, t_eval, p, rtol=rtol, atol=atol, method="stiff")
        return y, info["evaluations"], info["steps"]

    def scipy_run(method):
        def run():
            f = tolerant(model.ode_function(p))
            sol = solve_ivp(f, (0.0, t_end), y0, method=method, rtol=rtol, atol=atol,
                            t_eval=t_eval)
            if sol.status < 0:
                raise RuntimeError(f"{method}: {sol.message}")
            return sol.y.T, f.rhs.calls, None  # steps: counted separately
        return run

    cases = {"ours: CVODE BDF in C (native.integrate, method='stiff')": ours}
    for method in ("Radau", "BDF", "LSODA"):
        cases[f"scipy {method} + native RHS (ode_function)"] = scipy_run(method)
    failed = {}
    for key, fn in list(cases.items()):  # a baseline that fails is reported, not timed
        try:
            fn()
        except (RuntimeError, ValueError) as exc:
            failed[key] = str(exc).splitlines()[0][:60]
            del cases[key]
    best, first = timed_rounds(cases, rounds=3)
    # scipy's step counts: the same solver stepped by hand (untimed)
    steps = {f"scipy {m} + native RHS (ode_function)": _count_steps(model, p, y0, t_end, rtol,
                                                                  atol, m)
             for m in ("Radau", "BDF", "LSODA")
             if f"scipy {m} + native RHS (ode_function)" in cases}
    ref_key = next(iter(cases))
    rows = []
    for key in cases:
        y, evals, nsteps = first[key]
        nsteps = steps.get(key, nsteps)
        err = float((np.abs(y[:, cols] - ref) / scale).max())
        rows.append([key, f"{best[key] * 1e3:.1f}", ratio(best[key], best[ref_key]), evals,
                     nsteps, f"{best[key] / evals * 1e6:.2f}", f"{err:.1e}"])
    rows += [[key, "failed", "", "", "", "", why] for key, why in failed.items()]
    table(f"{name}; rtol {rtol:g}, atol {atol:g}; best of 4 runs",
          ["integrator + right-hand side", "ms", "vs ours", "RHS evals", "steps", "us/eval",
           "max rel. error"], rows,
          "max rel. error: against scipy Radau (rtol 1e-12, exact Jacobian) on the hand-written "
          "equations, per component relative to its largest value.")


def tolerant(rhs):
    """scipy's Newton iterations try wild states (e.g. at Van der Pol's jumps), where
    our RHS raises on non-finite values; scipy expects inf there and retries."""
    from bikemodels._native.stiff_test import NativeModelError

    def f(t, y):
        try:
            return rhs(t, y)
        except NativeModelError:
            return np.full(len(y), np.inf)
    f.rhs = rhs
    return f


def _count_steps(model, p, y0, t_end, rtol, atol, method):
    from scipy.integrate import BDF, LSODA, Radau

    solver = {"Radau": Radau, "BDF": BDF, "LSODA": LSODA}[method](
        tolerant(model.ode_function(p)), 0.0, y0, t_end, rtol=rtol, atol=atol)
    count = 0
    try:
        while solver.status == "running":
            solver.step()
            count += 1
    except (RuntimeError, ValueError):
        return "failed"
    return count


def plant_table():
    from bikemodels._native.stiff_test import NativeModel
    from bikemodels.whipple import Whipple

    rows = []
    whipple = Whipple().with_crowns(rear=0.3, front=0.05)
    q, u = whipple.upright_state(5.0, roll=0.05, roll_rate=0.3)
    wy = whipple.reduced_state(q, u)
    test = NativeModel()
    models = {
        "Whipple (n_y = 10), dt = 1 ms": (whipple.native, wy, whipple.p, q, 1e-3),
        "stiff_test (n_y = 5), dt = 1 ms": (test, np.array([2.0, 0.0, 1.0, 0.0, 0.0]),
                                            np.array([MU, *ROBERTSON]), None, 1e-3),
    }
    for name, (native, y0, p, qg, dt) in models.items():
        f = native.ode_function(p, q_guess=qg)
        for substeps in (1, 4):
            plant = native.plant(y0, p, q_guess=qg, substeps=substeps)
            best = interleaved_best({"step": lambda: plant.step(dt),
                                     "rhs": lambda: f(0.0, y0)}, repeat=5)
            before = plant.stats["evaluations"]
            plant.step(dt)
            per_step = plant.stats["evaluations"] - before
            rows.append([name, substeps, f"{best['step'] * 1e6:.1f}", per_step,
                         f"{best['rhs'] * 1e6:.2f}", ratio(best["step"], best["rhs"]),
                         f"{dt / best['step']:.0f}"])
    table("Fixed-step plant: Plant.step(dt) (ROS2, one Jacobian per call), best of 5",
          ["model", "substeps", "us/step", "RHS evals/step", "us/RHS (Python call)",
           "step vs RHS", "x real time"], rows,
          "us/RHS is one ode_function call from Python (C work plus call overhead); a step's "
          "evaluations run inside C.")


def main():
    require_installed_package()
    from bikemodels._native.stiff_test import NativeModel

    wall = time.perf_counter()
    banner("bench_stiff: compiled CVODE vs scipy Radau/BDF/LSODA on the same native RHS; "
           "fixed-step plant cost")
    model = NativeModel()
    for name, spec in PROBLEMS.items():
        stiff_table(model, name, spec)
    plant_table()
    print(f"\nbench_stiff done in {time.perf_counter() - wall:.0f} s")


if __name__ == "__main__":
    main()
