"""Slow, pure-Python/numpy evaluation of a codegen ``ModelSpec``: a test oracle.

This evaluates the *same sympy expressions* the emitter turns into C, but
through ``sympy.lambdify`` (numpy) and with its own constraint handling, so
tests can compare the generated C with an independent implementation of the
generic machinery (constraint rows, their time derivative, the KKT solve,
dependent speeds, projection onto the holonomic constraints).

Conventions (see ``codegen/spec.py``): ``q' = u``; ``M(q) u' = F(q, u, r) +
A(q)^T lam``; ``A(q) u = 0`` where the first ``n_hol`` rows of ``A`` are the
gradients of the holonomic constraints ``h(q) = 0`` and the remaining rows
are the coefficients of ``u`` in the nonholonomic constraints.

Everything here is computed independently of ``bikemodels/_native``:

* ``A`` is the Jacobian with respect to ``u`` of ``[grad(h) . u ; a(q) . u]``;
* ``(dA/dt) u`` is the time derivative of ``A(q) u`` holding ``u`` fixed,
  with ``q' = u``, i.e. ``d(A u)/dq . u`` (the Hessian quadratic form for the
  holonomic rows).

Parameters ``p`` are flat float arrays in ``spec.parameters`` order; inputs
``r`` in ``spec.inputs`` order (zero when not given).

Lambdifying the large mass matrix and forcing takes a while, so the
functions are cached at module level per spec name (a modified spec must
get a new name), and ``get_spec()`` memoises the (slow) ``build()``. The
benchmark parameter values are kept here, independent of the runtime's
``bikemodels.whipple.parameters``.
"""
from __future__ import annotations

import functools

import numpy as np
import sympy as sm
import sympy.physics.mechanics as me
from sympy.core.function import AppliedUndef

from tests.oracles import published

__all__ = ["ReferenceModel", "get_spec", "benchmark_parameters", "BENCHMARK"]

# Meijaard et al. (2007) Table 1 benchmark parameters (SI), as transcribed in
# tests/data/published/whipple.md, plus knife-edge crown radii.
BENCHMARK = {**published.table1(), "rcR": 0.0, "rcF": 0.0}


@functools.lru_cache(maxsize=None)
def get_spec(name: str = "whipple_toroidal"):
    """Build (once per process) the ModelSpec of the codegen model ``name``."""
    import importlib

    module = importlib.import_module("codegen." + name)
    return module.build()


def benchmark_parameters(spec, **overrides) -> np.ndarray:
    """Flat parameter array (``spec.parameters`` order) of the benchmark."""
    values = dict(BENCHMARK)
    values.update(overrides)
    missing = [qty.name for qty in spec.parameters if qty.name not in values]
    if missing:
        raise KeyError(f"no benchmark value for parameters {missing}")
    return np.array([float(values[qty.name]) for qty in spec.parameters])


# spec name -> dict of lambdified functions (shared by every ReferenceModel).
_CACHE: dict = {}


def _plain_symbols(quantities, prefix):
    return [sm.Symbol(f"{prefix}_{i}_{qty.name}", real=True)
            for i, qty in enumerate(quantities)]


def _lambdify_spec(spec) -> dict:
    q_dyn = [qty.symbol for qty in spec.coordinates]
    u_dyn = [qty.symbol for qty in spec.speeds]
    qs = _plain_symbols(spec.coordinates, "q")
    us = _plain_symbols(spec.speeds, "u")
    ps = [qty.symbol for qty in spec.parameters]
    rs = [qty.symbol for qty in spec.inputs]
    # q' = u: any Derivative(q(t), t) left in the expressions becomes u.
    t = me.dynamicsymbols._t
    derivs = {sm.Derivative(qd, t): ui for qd, ui in zip(q_dyn, us)}
    undef = {qd: qi for qd, qi in zip(q_dyn, qs)}
    undef.update({ud: ui for ud, ui in zip(u_dyn, us)})

    def plain(expr):
        out = sm.sympify(expr).xreplace(derivs).xreplace(undef)
        leftover = out.atoms(sm.Derivative) | out.atoms(AppliedUndef)
        if leftover:
            raise ValueError(f"unreplaced dynamic symbols {leftover}")
        return out

    M = sm.Matrix(spec.mass_matrix).applyfunc(plain)
    F = sm.Matrix(spec.forcing).applyfunc(plain)
    h = sm.Matrix([plain(e) for e in spec.holonomic])
    a_nh = sm.Matrix([plain(e) for e in spec.nonholonomic])
    n_hol = len(spec.holonomic)

    q_vec = sm.Matrix(qs)
    u_vec = sm.Matrix(us)
    # Velocity-level constraints b(q, u) = A(q) u.
    hol_rates = h.jacobian(q_vec) * u_vec if n_hol else sm.zeros(0, 1)
    b = sm.Matrix.vstack(hol_rates, a_nh)
    A = b.jacobian(u_vec)
    b_lin = A * u_vec
    # (dA/dt) u = d(A u)/dt with u' = 0 and q' = u.
    adot_u = b_lin.jacobian(q_vec) * u_vec
    energy = plain(spec.energy)
    dep = list(spec.dependent_coordinates)
    h_jac_dep = h.jacobian(sm.Matrix([qs[i] for i in dep]))

    def lam(args, expr):
        return sm.lambdify(args, expr, modules="numpy", cse=True)

    fq = (qs, ps)
    fqu = (qs, us, ps)
    funcs = {
        "M": lam(fq, M),
        "F": lam((qs, us, ps, rs), F),
        "h": lam(fq, h),
        "h_jac_dep": lam(fq, h_jac_dep),
        "A": lam(fq, A),
        "b": lam(fqu, b),
        "adot_u": lam(fqu, adot_u),
        "energy": lam(fqu, energy),
        "n_hol": n_hol,
        "n_con": A.shape[0],
        # Symbolic pieces some tests may want to inspect.
        "sym": {"q": qs, "u": us, "p": ps, "r": rs, "A": A, "adot_u": adot_u},
    }
    return funcs


class ReferenceModel:
    """Pure numpy evaluator of a ``ModelSpec`` (see module docstring)."""

    def __init__(self, spec):
        self.spec = spec
        if spec.name not in _CACHE:
            _CACHE[spec.name] = _lambdify_spec(spec)
        self._f = _CACHE[spec.name]
        self.n_q = len(spec.coordinates)
        self.n_u = len(spec.speeds)
        self.n_r = len(spec.inputs)
        self.n_hol = self._f["n_hol"]
        self.n_con = self._f["n_con"]
        self.dep_q = list(spec.dependent_coordinates)
        self.ind_q = [i for i in range(self.n_q) if i not in self.dep_q]
        self.dep_u = list(spec.dependent_speeds)
        self.ind_u = [i for i in range(self.n_u) if i not in self.dep_u]
        self.parameter_names = [qty.name for qty in spec.parameters]
        self.coordinate_names = [qty.name for qty in spec.coordinates]
        self.speed_names = [qty.name for qty in spec.speeds]

    # -- argument handling ------------------------------------------------
    def _args(self, q, p, u=None):
        q = np.asarray(q, dtype=float).reshape(self.n_q)
        p = np.asarray(p, dtype=float).reshape(len(self.parameter_names))
        out = [q]
        if u is not None:
            out.append(np.asarray(u, dtype=float).reshape(self.n_u))
        out.append(p)
        return out

    def _r(self, r):
        if r is None:
            return np.zeros(self.n_r)
        return np.asarray(r, dtype=float).reshape(self.n_r)

    @staticmethod
    def _mat(value, shape):
        return np.asarray(value, dtype=float).reshape(shape)

    # -- evaluated pieces ---------------------------------------------------
    def parameter_index(self, name):
        return self.parameter_names.index(name)

    def mass_matrix(self, q, p):
        q, p = self._args(q, p)
        return self._mat(self._f["M"](q, p), (self.n_u, self.n_u))

    def forcing(self, q, u, p, r=None):
        q, u, p = self._args(q, p, u)
        return self._mat(self._f["F"](q, u, p, self._r(r)), (self.n_u,))

    def holonomic(self, q, p):
        q, p = self._args(q, p)
        return self._mat(self._f["h"](q, p), (self.n_hol,))

    def constraint_matrix(self, q, p):
        """``A(q)``: holonomic gradients, then nonholonomic coefficients."""
        q, p = self._args(q, p)
        return self._mat(self._f["A"](q, p), (self.n_con, self.n_u))

    def constraint_residual(self, q, u, p):
        """``A(q) u`` evaluated directly from the constraint expressions."""
        q, u, p = self._args(q, p, u)
        return self._mat(self._f["b"](q, u, p), (self.n_con,))

    def adot_u(self, q, u, p):
        """``(dA/dt) u`` with ``q' = u``."""
        q, u, p = self._args(q, p, u)
        return self._mat(self._f["adot_u"](q, u, p), (self.n_con,))

    def energy(self, q, u, p):
        q, u, p = self._args(q, p, u)
        return float(self._f["energy"](q, u, p))

    # -- generic machinery -------------------------------------------------
    def solve(self, q, u, p, r=None):
        """Constrained accelerations and multipliers: ``(udot, lam)``.

        Solves ``[[M, A^T], [A, 0]] [udot; -lam] = [F; -(dA/dt) u]``.
        """
        M = self.mass_matrix(q, p)
        F = self.forcing(q, u, p, r)
        A = self.constraint_matrix(q, p)
        c = self.adot_u(q, u, p)
        n, m = self.n_u, self.n_con
        K = np.zeros((n + m, n + m))
        K[:n, :n] = M
        K[:n, n:] = A.T
        K[n:, :n] = A
        rhs = np.concatenate([F, -c])
        sol = np.linalg.solve(K, rhs)
        return sol[:n], -sol[n:]

    def dependent_speeds(self, q, u_independent, p):
        """Full speed vector satisfying ``A(q) u = 0``.

        ``u_independent`` holds the speeds at the indices not listed in
        ``spec.dependent_speeds`` (in increasing index order); the returned
        array (length ``n_u``) contains those unchanged plus the dependent
        speeds solved from the constraints.
        """
        A = self.constraint_matrix(q, p)
        u_ind = np.asarray(u_independent, dtype=float).reshape(len(self.ind_u))
        u = np.zeros(self.n_u)
        u[self.ind_u] = u_ind
        u[self.dep_u] = np.linalg.solve(A[:, self.dep_u], -A[:, self.ind_u] @ u_ind)
        return u

    def project_coordinates(self, q, p, tol=1e-14, max_iter=50):
        """Solve ``h(q) = 0`` for the dependent coordinates by Newton.

        The independent coordinates of ``q`` are kept; the dependent ones
        (``spec.dependent_coordinates``) are used as the initial guess.
        """
        q = np.array(q, dtype=float).reshape(self.n_q)
        p = np.asarray(p, dtype=float)
        for _ in range(max_iter):
            res = self.holonomic(q, p)
            J = self._mat(self._f["h_jac_dep"](q, p), (self.n_hol, len(self.dep_q)))
            step = np.linalg.solve(J, -res)
            q[self.dep_q] += step
            if np.max(np.abs(step)) <= tol * (1.0 + np.max(np.abs(q[self.dep_q]))):
                if np.max(np.abs(self.holonomic(q, p))) <= 1e-13:
                    return q
        raise RuntimeError(f"project_coordinates did not converge: h = {self.holonomic(q, p)}")
