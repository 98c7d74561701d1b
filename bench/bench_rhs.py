"""Right-hand side of the reduced ODE: our native path against other ways of
evaluating the same sympy equations, side by side in one process.

Every baseline evaluates the same M, F, (dA/dt)u, A, h, dh/dq expressions
and shares one numpy reduction mirroring bm_constrained.c (bench/reduction.py),
so only the evaluation technology differs. Times are the best of several
interleaved repeats (shared, noisy machine); ratios are to ours.

    .venv/bin/python -m bench.bench_rhs
"""
from __future__ import annotations

import tempfile
import time

import numpy as np

from bench.evaluators import (CasadiEvaluator, LambdifyEvaluator, NativeEvaluator, PyDyEvaluator,
                              SymengineEvaluator)
from bench.installed import require_installed_package
from bench.machine import banner
from bench.reduction import NumpyReduction, NumpyRHS
from bench.symbolic import FUNCTION_ARGS, check_manifest_order, symbolic_terms
from bench.tables import ratio, table
from bench.timing import interleaved_best, timed_rounds
from bench.whipple_case import make_case, random_states

BATCH = 100_000
CHUNK = 10_000  # states per numpy batch (bounds the memory of lambdify's temporaries)


def main():
    require_installed_package()
    wall = time.perf_counter()
    banner("bench_rhs: reduced ODE right-hand side, ours vs the same equations elsewhere")
    case = make_case()
    bike, q, u, y, r, p = case.bike, case.q, case.u, case.y, case.r, case.bike.p
    manifest = bike.native.manifest
    ops = {k: v["operations"] for k, v in manifest["functions"].items()}
    print("state: y = bike.reduced_state(*bike.upright_state(5.0, roll=0.05, roll_rate=0.3)), "
          "crowns rear 0.3 m, front 0.05 m")
    print("operations after CSE (manifest): "
          + ", ".join(f"{k} {ops[k]}" for k in ("eom", "constraints", "holonomic")))

    sym = symbolic_terms()
    check_manifest_order(sym, manifest)
    if manifest.get("source_hash") is not None:
        print(f"generated/ source hash {manifest['source_hash'][:12]}… (baselines are checked "
              f"numerically against it below)")
    red = NumpyReduction(manifest)
    native_ev = NativeEvaluator(bike.native)

    # -- build the baselines ------------------------------------------------
    evaluators, builds, notes = [], {}, []
    lam_np = LambdifyEvaluator(sym, "numpy")
    lam_math = LambdifyEvaluator(sym, "math")
    builds[lam_np.label] = lam_np.build_seconds
    builds[lam_math.label] = lam_math.build_seconds
    with tempfile.TemporaryDirectory(prefix="bikemodels-bench-pydy-") as pydy_dir:
        pydy, reason = PyDyEvaluator.build(pydy_dir, timeout=180.0)
        if pydy is None:
            notes.append(f"NOTE: {reason}")
            print(f"\nNOTE: {reason}\n")
        else:
            builds[pydy.label] = sum(v for k, v in pydy.build_seconds.items() if "wall" not in k)
            print("PyDy build (CythonMatrixGenerator: cse + C + Cython + gcc), s: "
                  + ", ".join(f"{k} {v:.1f}" for k, v in pydy.build_seconds.items()))
        optional = []
        for make, label in ((lambda: SymengineEvaluator(sym), SymengineEvaluator.label),
                            (CasadiEvaluator, CasadiEvaluator.label)):
            try:
                ev = make()
            except Exception as exc:  # e.g. symengine without LLVM, casadi missing
                notes.append(f"NOTE: {label} skipped: {type(exc).__name__}: {exc}")
                print(notes[-1])
                continue
            bs = ev.build_seconds
            builds[label] = sum(bs.values()) if isinstance(bs, dict) else bs
            optional.append(ev)
        evaluators = [lam_np, lam_math] + ([pydy] if pydy else []) + optional

        # -- agreement of the expressions ---------------------------------
        values = {"q": q, "u": u, "r": r, "p": p}
        worst_expr = {}
        for ev in evaluators:
            worst_expr[ev.label] = max(
                float(np.abs(getattr(ev, name)(*[values[a] for a in args])
                             - getattr(native_ev, name)(*[values[a] for a in args])).max())
                for name, args in FUNCTION_ARGS.items())

        # -- 1. one call from Python ---------------------------------------
        ours = bike.ode_function(q_guess=q)
        ref = ours(0.0, y)
        rhs = {"ours: bike.ode_function(q_guess=q)(0.0, y)": ours}
        rhs["ours' C functions + numpy reduction (split)"] = NumpyRHS(native_ev, red, p, r, q)
        for ev in evaluators:
            rhs[f"{ev.label} + numpy reduction"] = NumpyRHS(ev, red, p, r, q)
        diffs = {k: float(np.abs(f(0.0, y) - ref).max()) for k, f in rhs.items()}
        best = interleaved_best({k: (lambda f=f: f(0.0, y)) for k, f in rhs.items()},
                                repeat=7, target=0.05)
        t0 = best[next(iter(rhs))]
        rows = []
        for k in rhs:
            label = k.split(" + ")[0]
            rows.append([k, f"{best[k] * 1e6:.2f}", ratio(best[k], t0),
                         f"{builds[label]:.1f}" if label in builds else "-",
                         f"{diffs[k]:.1e}"])
        table("1a. RHS, one call from Python (best of 7 interleaved repeats)",
              ["implementation", "us/call", "vs ours", "build s", "max|y'-ours|"], rows,
              "split row: our generated C called per function from Python, reduction in "
              "numpy: what the numpy reduction itself costs.\nRepeated calls at one y: the "
              "warm start is exact, so every route does 1 h evaluation and no Newton step\n"
              "(along a trajectory, 1-2 steps: see bench_simulation's us/eval).")

        # expression evaluation alone, one state: eom = M, F, (dA/dt) u
        cases = {"ours: native.evaluate('eom', q, u, r, p)":
                 lambda: bike.native.evaluate("eom", q, u, r, p)}
        for ev in evaluators:
            cases[ev.label] = lambda ev=ev: ev.eom(q, u, r, p)
        best = interleaved_best(cases, repeat=7, target=0.05)
        t0 = best[next(iter(cases))]
        rows = [[k, f"{best[k] * 1e6:.2f}", ratio(best[k], t0),
                 f"{worst_expr[k]:.1e}" if k in worst_expr else "-"] for k in cases]
        table(f"1b. expressions alone, one call: eom = M, F, (dA/dt)u ({ops['eom']} ops after "
              f"CSE)", ["implementation", "us/call", "vs ours", "max|out-C| (all 3 fns)"],
              rows, "ours includes the Python wrapper's argument checks (evaluate); "
              "symengine uses unsafe_real into a preallocated buffer, CasADi Function.buffer.")

    # -- 2. batches ------------------------------------------------------------
    Y = random_states(case, BATCH)
    ref_rows = bike.native.state_derivative(Y, p, q_guess=q)[0]
    batched = [ev for ev in evaluators if ev.batch]
    cases = {"ours: native.state_derivative(Y, p, q_guess=q)":
             lambda: bike.native.state_derivative(Y, p, q_guess=q)}
    cases["ours' C rows + numpy batch reduction (split)"] = (
        lambda: red.state_derivative_rows(native_ev, Y, r, p, q, chunk=CHUNK))
    for ev in batched:
        cases[f"{ev.label} + numpy batch reduction"] = (
            lambda ev=ev: red.state_derivative_rows(ev, Y, r, p, q, chunk=CHUNK))
    slow = [k for k in cases if k.startswith(CasadiEvaluator.label)]
    best, first = timed_rounds(cases, rounds=3, slow=slow, slow_rounds=1)
    diffs = {k: float(np.abs((v[0] if isinstance(v, tuple) else v) - ref_rows).max())
             for k, v in first.items()}
    t0 = best[next(iter(cases))]
    rows = [[k, f"{best[k] / BATCH * 1e9:.0f}", ratio(best[k], t0), f"{best[k]:.2f}",
             f"{diffs[k]:.1e}"] for k in cases]
    table(f"2a. RHS, batch of {BATCH:,} states (best of 4 runs; CasADi: of 2)",
          ["implementation", "ns/state", "vs ours", "total s", "max|y'-ours|"], rows,
          f"states: random around the benchmark state (roll, steer within 0.15 rad); each row "
          f"projects from q_guess = q, as ours does. Baselines run in chunks of {CHUNK:,}.")

    _, Q, U, _ = bike.native.state_derivative(Y, p, q_guess=q)
    cases = {"ours: native.evaluate_rows('eom', Q, U, p)":
             lambda: bike.native.evaluate_rows("eom", Q, U, p)}

    def chunked(ev):
        def run():
            for s in range(0, BATCH, CHUNK):
                ev.rows("eom", Q[s:s + CHUNK], U[s:s + CHUNK], r, p)
        return run

    for ev in batched:
        cases[ev.label] = chunked(ev)
    best, _ = timed_rounds(cases, rounds=3, slow=[CasadiEvaluator.label], slow_rounds=1)
    t0 = best[next(iter(cases))]
    rows = [[k, f"{best[k] / BATCH * 1e9:.0f}", ratio(best[k], t0),
             f"{best[k] / BATCH * 1e9 / ops['eom']:.2f}"] for k in cases]
    table(f"2b. expressions alone, batch of {BATCH:,}, best of 4 (CasADi 2): eom = M, F, (dA/dt)u "
          f"({ops['eom']} ops after CSE)", ["implementation", "ns/state", "vs ours", "ns/op"],
          rows, "lambdify: numpy broadcasting over a chunk; symengine: one (N, 48) call; "
          "CasADi: Function.map(N, 'serial').\nns/op divides by OUR operation count "
          "(symengine runs its own CSE).")
    for note in notes:
        print(note)
    print(f"\nbench_rhs done in {time.perf_counter() - wall:.0f} s")


if __name__ == "__main__":
    main()
