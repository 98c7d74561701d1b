"""10 s of nonlinear simulation at rtol 1e-10, atol 1e-12.

scipy's RK45, DOP853 and LSODA each driven by (a) the sympy-lambdify RHS
(same equations, numpy reduction; numpy and math modules) and (b) our native
RHS (bike.ode_function), and (c) our compiled Dormand-Prince 5(4)
integrator. All runs are checked to agree at the end state.

    .venv/bin/python -m bench.bench_simulation
"""
from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from bench.evaluators import LambdifyEvaluator
from bench.installed import require_installed_package
from bench.machine import banner
from bench.reduction import NumpyReduction, NumpyRHS
from bench.symbolic import check_manifest_order, symbolic_terms
from bench.tables import ratio, table
from bench.whipple_case import make_case

DURATION, RTOL, ATOL = 10.0, 1e-10, 1e-12
METHODS = ("RK45", "DOP853", "LSODA")


def main():
    require_installed_package()
    wall = time.perf_counter()
    banner(f"bench_simulation: {DURATION:.0f} s of nonlinear simulation, rtol {RTOL:g}, "
           f"atol {ATOL:g}")
    case = make_case()
    bike, q, y0, r, p = case.bike, case.q, case.y, case.r, case.bike.p
    print("initial state: bike.upright_state(5.0, roll=0.05, roll_rate=0.3), crowns rear 0.3 m, "
          "front 0.05 m; output every 10 ms (1001 times)")
    sym = symbolic_terms()
    check_manifest_order(sym, bike.native.manifest)
    red = NumpyReduction(bike.native.manifest)
    lambdas = {"lambdify numpy": LambdifyEvaluator(sym, "numpy"),
               "lambdify math": LambdifyEvaluator(sym, "math")}
    t_eval = np.linspace(0.0, DURATION, int(round(DURATION * 100)) + 1)

    def compiled():
        out, info = bike.native.integrate(y0, t_eval, p, q_guess=q, rtol=RTOL, atol=ATOL)
        return out[-1], info["evaluations"]

    def simulate():
        sim = bike.simulate(DURATION, case.q, case.u, method="native", rtol=RTOL, atol=ATOL)
        return sim.y[-1], sim.calls

    def scipy_run(method, make_rhs):
        def run():
            f = make_rhs()
            sol = solve_ivp(f, (0.0, DURATION), y0, method=method, rtol=RTOL, atol=ATOL,
                            t_eval=t_eval)
            if sol.status < 0:
                raise RuntimeError(f"{method}: {sol.message}")
            return sol.y[:, -1], f.calls
        return run

    runs = {("compiled DP5(4)", "ours: native.integrate"): compiled,
            ("compiled DP5(4)", "ours: bike.simulate (+ outputs)"): simulate}
    for method in METHODS:
        runs[(f"scipy {method}", "native RHS")] = scipy_run(
            method, lambda: bike.ode_function(q_guess=q))
        for name, ev in lambdas.items():
            runs[(f"scipy {method}", f"{name} RHS")] = scipy_run(
                method, lambda ev=ev: NumpyRHS(ev, red, p, r, q))

    # One warm-up / checking run each, then best-of interleaved repeats; the
    # slow lambdify runs are repeated fewer times.
    results, best = {}, {}
    for key, fn in runs.items():
        start = time.perf_counter()
        results[key] = fn()
        best[key] = time.perf_counter() - start
    for round_ in range(4):
        for key, fn in runs.items():
            if "lambdify" in key[1] and round_ >= 2:
                continue
            start = time.perf_counter()
            fn()
            best[key] = min(best[key], time.perf_counter() - start)

    ref_key = ("compiled DP5(4)", "ours: native.integrate")
    ref_y, t_ref = results[ref_key][0], best[ref_key]
    rows, worst = [], 0.0
    for key in runs:
        yend, calls = results[key]
        same_method_native = results.get((key[0], "native RHS"), results[ref_key])[0]
        diff = float(np.abs(yend - ref_y).max())
        worst = max(worst, diff)
        rows.append([key[0], key[1], f"{best[key] * 1e3:.1f}", calls,
                     f"{best[key] / calls * 1e6:.2f}", ratio(best[key], t_ref),
                     f"{DURATION / best[key]:.0f}", f"{diff:.1e}",
                     f"{np.abs(yend - same_method_native).max():.1e}"])
    table(f"{DURATION:.0f} s simulated; best of 5 (native) / 3 (lambdify) interleaved runs",
          ["integrator", "RHS", "ms", "RHS evals", "us/eval", "vs compiled", "x real time",
           "|y(10)-compiled|", "|y(10)-same, native|"], rows,
          "|y(10)-compiled|: max abs difference of the end state from our compiled run "
          "(theta_R ~ -167 rad, x ~ 48 m);\n|y(10)-same, native|: from the same scipy method "
          "driven by our native RHS (same algorithm, so only rounding differs).")
    scale = float(np.abs(ref_y).max())
    print(f"\nend-state agreement: max |difference| over all runs {worst:.2e} "
          f"(largest |state| {scale:.0f}, relative {worst / scale:.1e}; rtol {RTOL:g})")
    if worst > 1e-6 * max(1.0, scale):
        print("WARNING: runs disagree more than expected at this tolerance")
    print(f"\nbench_simulation done in {time.perf_counter() - wall:.0f} s")


if __name__ == "__main__":
    main()
