"""The symbolic terms (bench.symbolic) evaluated by each technology compared:
our generated C, sympy lambdify, PyDy's Cython generator, symengine's LLVM
Lambdify and the generated CasADi functions.

Every evaluator has the C functions' flat outputs: eom(q, u, r, p) -> (96,),
constraints(q, p) -> (54,), holonomic(q, p) -> (20,), so one numpy reduction
(bench.reduction) serves them all and only the evaluation differs between
rows of a table.
"""
from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from bench.paths import ROOT
from bench.symbolic import FUNCTION_ARGS, FUNCTIONS, Symbolic


class Evaluator:
    """eom(q, u, r, p) -> (96,), constraints(q, p) -> (54,), holonomic(q, p) -> (20,).

    ``rows(name, Q, U, r, p)`` evaluates at each row of Q, U: (N, size).
    """

    label = "?"
    batch = False

    def _call(self, name, *args):
        """One generated function's flat output for one state."""
        raise NotImplementedError

    def eom(self, q, u, r, p):
        return self._call("eom", q, u, r, p)

    def constraints(self, q, p):
        return self._call("constraints", q, p)

    def holonomic(self, q, p):
        return self._call("holonomic", q, p)

    def rows(self, name, Q, U, r, p):
        raise NotImplementedError


class NativeEvaluator(Evaluator):
    """Our generated C, called one function at a time (for cross-checks)."""

    label = "ours (generated C)"
    batch = True

    def __init__(self, native):
        self.native = native

    def eom(self, q, u, r, p):
        return self.native.evaluate("eom", q, u, r, p)

    def constraints(self, q, p):
        return self.native.evaluate("constraints", q, None, None, p)

    def holonomic(self, q, p):
        return self.native.evaluate("holonomic", q, None, None, p)

    def rows(self, name, Q, U, r, p):
        return self.native.evaluate_rows(name, Q, U, p)  # r = 0 in evaluate_rows


class LambdifyEvaluator(Evaluator):
    """sympy.lambdify of the same CSE'd expressions (what lambdify(cse=True) makes,
    with the canonical CSE order codegen uses), numpy or math module."""

    def __init__(self, sym: Symbolic, module="numpy"):
        import sympy as sm
        self.module = module
        self.label = f"sympy lambdify ({module}, cse)"
        self.batch = module == "numpy"
        start = time.perf_counter()
        self.f = {}
        for name in FUNCTIONS:
            cached = sym.cse[name]
            self.f[name] = sm.lambdify(sym.args(name), sym.exprs[name], modules=module,
                                       cse=lambda expr, c=cached: c)
        self.sizes = {name: len(sym.exprs[name]) for name in FUNCTIONS}
        self.build_seconds = time.perf_counter() - start

    def eom(self, q, u, r, p):
        return np.array(self.f["eom"](q.tolist(), u.tolist(), r.tolist(), p.tolist()))

    def constraints(self, q, p):
        return np.array(self.f["constraints"](q.tolist(), p.tolist()))

    def holonomic(self, q, p):
        return np.array(self.f["holonomic"](q.tolist(), p.tolist()))

    def rows(self, name, Q, U, r, p):
        """Broadcasting over states: each coordinate is a row of Q.T."""
        n = Q.shape[0]
        full = {"q": np.ascontiguousarray(Q.T), "u": np.ascontiguousarray(U.T),
                "r": list(r), "p": list(p)}
        res = self.f[name](*[full[a] for a in FUNCTION_ARGS[name]])
        out = np.empty((self.sizes[name], n), dtype=np.result_type(Q, U))
        for k, v in enumerate(res):
            out[k] = v  # constant entries broadcast
        return out.T


PYDY_SPLIT = {  # the same flat expressions, grouped as the matrices handed to PyDy
    "eom": [(0, 81, (9, 9)), (81, 90, (9, 1)), (90, 96, (6, 1))],  # M, F, (dA/dt) u
    "constraints": [(0, 54, (6, 9))],  # A
    "holonomic": [(0, 2, (2, 1)), (2, 20, (2, 9))],  # h, dh/dq
}


class PyDyEvaluator(Evaluator):
    """PyDy's CythonMatrixGenerator (sympy.cse + C + Cython, Python's default
    CFLAGS) on the same matrices. Built in a child process (bench.pydy_build),
    with a time limit."""

    label = "PyDy CythonMatrixGenerator"

    def __init__(self, directory, build_seconds):
        self.build_seconds = build_seconds
        self.f, self.out = {}, {}
        for name in FUNCTIONS:
            so = sorted((Path(directory) / name).glob("bench_*.so"))
            if not so:
                raise RuntimeError(f"PyDy build produced no module for {name}")
            modname = so[0].name.split(".")[0]
            spec = importlib.util.spec_from_file_location(modname, so[0])
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            self.f[name] = module.eval
            size = PYDY_SPLIT[name][-1][1]
            buf = np.empty(size)
            self.out[name] = (buf, [buf[a:b] for a, b, _ in PYDY_SPLIT[name]])

    @classmethod
    def build(cls, directory, timeout=180.0):
        """(evaluator, None) or (None, reason). Wall time limit ``timeout`` seconds."""
        try:
            import pydy  # noqa: F401
        except ImportError:
            return None, "pydy is not installed (pip install pydy==0.9.4)"
        # from the checkout root, where bench and codegen import from
        cmd = [sys.executable, "-m", "bench.pydy_build", str(directory)]
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            output, _ = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, 9)  # the child and its compiler, which we started
            proc.communicate()
            return None, (f"PyDy's build exceeded {timeout:.0f} s and was stopped: "
                          f"PyDy skipped")
        wall = time.perf_counter() - start
        if proc.returncode != 0:
            tail = output.decode(errors="replace").strip().splitlines()[-5:]
            return None, "PyDy's build failed: " + " | ".join(tail)
        seconds = json.loads((Path(directory) / "build.json").read_text())
        seconds["wall (child process)"] = wall
        return cls(directory, seconds), None

    def _call(self, name, *args):
        buf, views = self.out[name]
        self.f[name](*args, *views)
        return buf.copy()


class SymengineEvaluator(Evaluator):
    """symengine Lambdify(backend="llvm", cse=True) of the same expressions."""

    label = "symengine Lambdify (LLVM, cse)"
    batch = True

    def __init__(self, sym: Symbolic, opt_level=3):
        import symengine as se
        self.build_seconds = {}
        self.f, self.inp, self.outbuf, self.slices = {}, {}, {}, {}
        for name in FUNCTIONS:
            start = time.perf_counter()
            args = [s for group in sym.args(name) for s in group]
            exprs = [se.sympify(e) for e in sym.exprs[name]]
            self.f[name] = se.Lambdify([se.sympify(a) for a in args], exprs, backend="llvm",
                                       cse=True, opt_level=opt_level)
            self.build_seconds[name] = time.perf_counter() - start
            self.inp[name] = np.empty(len(args))
            self.outbuf[name] = np.empty(len(exprs))
            off, sl = 0, []
            for group in sym.args(name):
                sl.append(slice(off, off + len(group)))
                off += len(group)
            self.slices[name] = sl

    def _call(self, name, *args):
        inp = self.inp[name]
        for s, a in zip(self.slices[name], args):
            inp[s] = a
        out = np.empty_like(self.outbuf[name])
        self.f[name].unsafe_real(inp, out)
        return out

    def rows(self, name, Q, U, r, p):
        n = Q.shape[0]
        full = {"q": Q, "u": U, "r": np.broadcast_to(r, (n, len(r))),
                "p": np.broadcast_to(p, (n, len(p)))}
        inp = np.hstack([full[a] for a in FUNCTION_ARGS[name]])
        return self.f[name](inp)


class CasadiEvaluator(Evaluator):
    """The generated CasADi SX functions (CasADi's virtual machine): Function.buffer
    for one state, Function.map(N, "serial") for many."""

    label = "CasADi SX (generated)"
    batch = True

    def __init__(self):
        from bikemodels.casadi_functions import casadi_functions
        start = time.perf_counter()
        self.f = casadi_functions(names=list(FUNCTIONS))
        self.build_seconds = time.perf_counter() - start
        self.args, self.res, self.trigger, self.maps = {}, {}, {}, {}
        for name, fn in self.f.items():
            buf, trigger = fn.buffer()
            arrays = [np.zeros(fn.size1_in(i)) for i in range(fn.n_in())]
            out = np.zeros(fn.size1_out(0))
            for i, a in enumerate(arrays):
                buf.set_arg(i, memoryview(a))
            buf.set_res(0, memoryview(out))
            self.args[name], self.res[name], self.trigger[name] = arrays, out, (buf, trigger)

    def _call(self, name, *values):
        for a, v in zip(self.args[name], values):
            a[:] = v
        self.trigger[name][1]()
        return self.res[name].copy()

    def rows(self, name, Q, U, r, p):
        n = Q.shape[0]
        key = (name, n)
        if key not in self.maps:
            self.maps[key] = self.f[name].map(n, "serial")
        full = {"q": Q.T, "u": U.T, "r": r, "p": p}  # r, p broadcast by CasADi
        return np.asarray(self.maps[key](*[full[a] for a in FUNCTION_ARGS[name]])).T
