"""The linear matrices M, C1, K0, K2 (Meijaard 2007 form) for a new parameter set.

Ours: ``Whipple(params).linear_matrices()`` (exact first-order terms from the
generated ``linear`` function, reduced numerically). Baselines, the
independent route: numerical linearisation of the reduced ODE built from
the same sympy equations (lambdify + numpy reduction), by central
differences and by complex step, at v = 0 and v = 1 as ours does:

    B = d(acc)/d(T_roll, T_steer) = M^-1,   d(acc)/dq = -M^-1 K(v),
    d(acc)/dq' = -M^-1 v C1,    K0 = K(0) / g,  K2 = K(1) - K(0),

with acc = (roll'', steer''), q = (roll, steer). Also: the symbolic
regeneration ``python -m codegen <tmp>`` timed once.

    .venv/bin/python -m bench.bench_linear
"""
from __future__ import annotations

import filecmp
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench.evaluators import LambdifyEvaluator
from bench.installed import require_installed_package
from bench.machine import banner
from bench.paths import ROOT
from bench.reduction import NumpyReduction
from bench.symbolic import check_manifest_order, symbolic_terms
from bench.tables import ratio, table
from bench.timing import interleaved_best
from bench.whipple_case import make_case


def new_parameters(base):
    """A parameter set the model has not seen: other crowns, a heavier rider, more trail."""
    return base.replace(rcR=0.2, rcF=0.08, mB=90.0, c=0.09)


class NumericLinearisation:
    """Lateral M, C1, K0, K2 from derivatives of a reduced-ODE function f(y, r)."""

    def __init__(self, state_names, g, rR):
        self.g, self.rR = g, rR
        idx = {name: k for k, name in enumerate(state_names)}
        self.q_lat = [idx["roll"], idx["steer"]]
        self.u_lat = [idx["u_roll"], idx["u_steer"]]
        self.wheel = idx["u_theta_R"]
        self.ny = len(state_names)

    def upright(self, speed):
        y = np.zeros(self.ny)
        y[self.wheel] = -speed / self.rR
        return y

    def matrices(self, jac):
        """jac(v) -> (d acc/dq_lat, d acc/du_lat, d acc/dr_lat), each 2x2."""
        out = {}
        for v in (0.0, 1.0):
            Jq, Ju, Jr = jac(v)
            M = np.linalg.inv(Jr)
            out[v] = (M, -M @ Ju, -M @ Jq)
        M, _, K_0 = out[0.0]
        _, C_1, K_1 = out[1.0]
        return {"M": M, "C1": C_1, "K0": K_0 / self.g, "K2": K_1 - K_0}

    def central(self, f, rel_step=6e-6):
        """f(y, r) -> ydot; central differences, step rel_step * max(1, |x|)."""
        def jac(v):
            y0, r0 = self.upright(v), np.zeros(3)
            cols = {"q": [], "u": [], "r": []}
            for kind, indices in (("q", self.q_lat), ("u", self.u_lat), ("r", [0, 1])):
                for j in indices:
                    base = (y0 if kind != "r" else r0)[j]
                    h = rel_step * max(1.0, abs(base))
                    plus, minus = [], []
                    for sign, store in ((1.0, plus), (-1.0, minus)):
                        y, r = y0.copy(), r0.copy()
                        (y if kind != "r" else r)[j] += sign * h
                        store.append(f(y, r)[self.u_lat])
                    cols[kind].append((plus[0] - minus[0]) / (2 * h))
            return (np.column_stack(cols["q"]), np.column_stack(cols["u"]),
                    np.column_stack(cols["r"]))
        return self.matrices(jac)

    def complex_step(self, f, h=1e-20):
        """f(y, r) accepting complex input; d/dx = Im f(x + i h) / h."""
        def jac(v):
            y0, r0 = self.upright(v).astype(complex), np.zeros(3, complex)
            cols = {"q": [], "u": [], "r": []}
            for kind, indices in (("q", self.q_lat), ("u", self.u_lat), ("r", [0, 1])):
                for j in indices:
                    y, r = y0.copy(), r0.copy()
                    (y if kind != "r" else r)[j] += 1j * h
                    cols[kind].append(f(y, r)[self.u_lat].imag / h)
            return (np.column_stack(cols["q"]), np.column_stack(cols["u"]),
                    np.column_stack(cols["r"]))
        return self.matrices(jac)


def _without_hash(path):
    return [line for line in path.read_text().splitlines() if "source hash" not in line
            and "source_hash" not in line]


def time_codegen():
    """``python -m codegen <tmp>`` once; compare its output with generated/."""
    with tempfile.TemporaryDirectory(prefix="bikemodels-bench-codegen-") as out:
        env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "codegen", out], cwd=ROOT, env=env,
                              capture_output=True, text=True, timeout=600)
        seconds = time.perf_counter() - start
        if proc.returncode != 0:
            return seconds, f"FAILED (exit {proc.returncode}): {proc.stderr.strip()[-400:]}", ""
        new = {p.name for p in Path(out).iterdir()}
        old = {p.name for p in (ROOT / "generated").iterdir() if p.is_file()}
        same, differ, _ = filecmp.cmpfiles(out, ROOT / "generated", sorted(new & old),
                                           shallow=False)
        # The source hash (of every codegen/*.py) is printed into each file; a
        # change elsewhere in codegen/ alters only those lines.
        hash_only = [name for name in differ
                     if _without_hash(Path(out) / name) == _without_hash(ROOT / "generated" / name)]
        really = [name for name in differ if name not in hash_only]
        verdict = (f"{len(same)} of {len(new & old)} files byte-identical to generated/"
                   + (f"; {len(hash_only)} differ only in their source-hash lines"
                      if hash_only else "")
                   + (f"; DIFFERENT: {', '.join(really)}" if really else "")
                   + (f"; only in the new output: {', '.join(sorted(new - old))}"
                      if new - old else ""))
        return seconds, verdict, proc.stdout.strip()


def main():
    require_installed_package()
    # imported after the check, so a missing build is named with its cure
    from bikemodels.whipple import Whipple

    wall = time.perf_counter()
    banner("bench_linear: M, C1, K0, K2 for a new parameter set")
    case = make_case()
    params = new_parameters(case.bike.parameters)
    print("new parameter set: benchmark with rcR 0.2, rcF 0.08, mB 90 kg, trail c 0.09 m")

    # -- ours ----------------------------------------------------------------
    ours = Whipple(params)
    mats = ours.linear_matrices()
    best = interleaved_best({
        "construct": lambda: Whipple(params),
        "linear_matrices": lambda: ours.linear_matrices(),
        "both": lambda: Whipple(params).linear_matrices(),
        "C alone": lambda: (ours.native.evaluate("linear", u=[0.0], p=ours.p),
                            ours.native.evaluate("linear", u=[1.0], p=ours.p)),
    }, repeat=7, target=0.1)

    # -- the independent route: same sympy equations, numeric linearisation --
    sym = symbolic_terms()
    check_manifest_order(sym, ours.native.manifest)
    red = NumpyReduction(ours.native.manifest)
    lam = LambdifyEvaluator(sym, "numpy")
    lam_math = LambdifyEvaluator(sym, "math")
    p = params.to_array()
    lin = NumericLinearisation(ours.state_names, params.g, params.rR)

    def reduced(ev, dtype=float, tol_imag=None):
        p_c = p.astype(dtype)

        def f(y, r):
            q_work = np.zeros(red.n, dtype=dtype)  # upright guess; Newton finds z, pitch
            return red.state_derivative(ev, y, np.asarray(r, dtype), p_c, q_work,
                                        tol_imag=tol_imag)[0]
        return f

    def native_f(y, r):
        return ours.native.state_derivative(y, p, r, q_guess=np.zeros(red.n))[0]

    routes = {
        "central differences, lambdify numpy RHS": lambda: lin.central(reduced(lam)),
        "central differences, lambdify math RHS": lambda: lin.central(reduced(lam_math)),
        "complex step, lambdify numpy RHS": lambda: lin.complex_step(
            reduced(lam, complex, tol_imag=1e-13 * 1e-20)),
        "central differences, our native RHS": lambda: lin.central(native_f),
    }
    results = {name: fn() for name, fn in routes.items()}
    cases = {"ours: Whipple(params).linear_matrices()": lambda: Whipple(params).linear_matrices()}
    cases.update(routes)
    timing = interleaved_best(cases, repeat=5, target=0.1)
    t0 = timing["ours: Whipple(params).linear_matrices()"]

    def error(res):
        worst = 0.0
        for key in ("M", "C1", "K0", "K2"):
            ref = getattr(mats, key)
            worst = max(worst, float(np.abs(res[key] - ref).max() / np.abs(ref).max()))
        return worst

    rows = [["ours: Whipple(params)  (construction)", f"{best['construct'] * 1e3:.3f}", "", "", ""],
            ["ours: .linear_matrices()", f"{best['linear_matrices'] * 1e3:.3f}", "", "2", ""],
            ["  of which the generated C (evaluate x2)", f"{best['C alone'] * 1e3:.3f}", "", "2",
             ""],
            ["ours: Whipple(params).linear_matrices()", f"{t0 * 1e3:.3f}", "1.00x", "", "0"]]
    calls = {"central": 24, "complex": 12}
    for name in routes:
        n_calls = calls["complex" if "complex" in name else "central"]
        rows.append([name, f"{timing[name] * 1e3:.3f}", ratio(timing[name], t0), n_calls,
                     f"{error(results[name]):.1e}"])
    table("linear matrices for a new parameter set (best of 5-7 interleaved repeats)",
          ["route", "ms", "vs ours", "calls", "max rel. diff from ours"], rows,
          "calls: ours = 2 evaluations of the generated 'linear' function (v = 0, 1) + numpy "
          "reduction;\nnumeric routes = RHS evaluations (6 directions x 2 speeds, x2 for "
          "central differences); diff = max |X - X_ours| / max |X_ours| over M, C1, K0, K2.")
    print("\nours, for reference:")
    for key in ("M", "C1", "K0", "K2"):
        print(f"  {key:2s} = {np.array2string(getattr(mats, key), precision=6, separator=', ')}"
              .replace("\n", " "))

    # -- symbolic regeneration ---------------------------------------------------
    print("\nregenerating the model symbolically: python -m codegen <tmp dir> (once) ...",
          flush=True)
    seconds, verdict, output = time_codegen()
    for line in output.splitlines():
        print(f"  | {line}")
    table("symbolic regeneration (python -m codegen, into a temp dir)",
          ["step", "s"], [["python -m codegen <tmp>", f"{seconds:.1f}"]],
          "(the C extension build that follows a regeneration is not included)\n"
          f"output check: {verdict}")
    print(f"\nbench_linear done in {time.perf_counter() - wall:.0f} s")


if __name__ == "__main__":
    main()
