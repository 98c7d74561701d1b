"""The numeric reduction of the native solver (bikemodels/_native/bm_constrained.c),
mirrored once in numpy and shared by every baseline evaluator
(bench.evaluators), so the baselines differ from ours only in how they
evaluate the expressions."""
from __future__ import annotations

import numpy as np

PROJECT_TOL, PROJECT_MAXIT = 1e-13, 50  # the native defaults (bm_model.pxi)


class NumpyReduction:
    """bm_constrained.c in numpy: Newton projection of the dependent coordinates
    (warm start), dependent speeds from A u = 0, partitioned solve of
    M u' = F + A^T lam (C^T M C a = C^T (F - M d)), multipliers from
    A_dep^T lam = (M u' - F)_dep. As in the C, A_dep is factorised once per
    state and reused (here: one inverse) for the speeds, C, d and lam.

    Works for complex states too (complex-step differentiation): then the
    Newton test asks both |Re h| <= tol and |Im h| <= tol_imag.
    """

    def __init__(self, manifest):
        sizes = manifest["sizes"]
        self.n, self.m, self.n_hol = sizes["n_q"], sizes["n_constraints"], sizes["n_hol"]
        self.dep_q = list(manifest["dependent_coordinates"])
        self.dep_u = list(manifest["dependent_speeds"])
        self.ind_q = [i for i in range(self.n) if i not in self.dep_q]
        self.ind_u = [i for i in range(self.n) if i not in self.dep_u]
        self.n_iq, self.n_iu = len(self.ind_q), len(self.ind_u)

    # one state -----------------------------------------------------------
    def project(self, ev, q, p, tol=PROJECT_TOL, maxit=PROJECT_MAXIT, tol_imag=None):
        h, dep = self.n_hol, self.dep_q
        for it in range(maxit + 1):
            hol = ev.holonomic(q, p)
            res = hol[:h]
            if not np.all(np.isfinite(hol)):
                raise FloatingPointError("NaN in the holonomic constraints")
            worst = np.abs(res.real).max()
            if tol_imag is not None:
                done = worst <= tol and np.abs(res.imag).max() <= tol_imag
            else:
                done = worst <= tol
            if done:
                return it
            if it == maxit:
                break
            grad = hol[h:].reshape(h, self.n)
            q[dep] += np.linalg.solve(grad[:, dep], -res)
        raise RuntimeError("projection did not converge")

    def state_derivative(self, ev, y, r, p, q_work, tol=PROJECT_TOL, maxit=PROJECT_MAXIT,
                         tol_imag=None):
        """y' for the reduced state y; q_work holds the warm start and gets the full q."""
        n, m = self.n, self.m
        ind_q, ind_u, dep_u = self.ind_q, self.ind_u, self.dep_u
        q_work[ind_q] = y[:self.n_iq]
        self.project(ev, q_work, p, tol, maxit, tol_imag)
        A = ev.constraints(q_work, p).reshape(m, n)
        A_inv = np.linalg.inv(A[:, dep_u])
        C_dep = -A_inv @ A[:, ind_u]  # null-space basis: C_ind = I
        u_ind = y[self.n_iq:]
        u = np.zeros(n, dtype=np.result_type(y, q_work))
        u[ind_u] = u_ind
        u[dep_u] = C_dep @ u_ind
        eom = ev.eom(q_work, u, r, p)
        M = eom[:n * n].reshape(n, n)
        F, bias = eom[n * n:n * n + n], eom[n * n + n:]
        C = np.zeros((n, self.n_iu), dtype=C_dep.dtype)
        C[ind_u, np.arange(self.n_iu)] = 1.0
        C[dep_u] = C_dep
        d = np.zeros(n, dtype=C_dep.dtype)
        d[dep_u] = -A_inv @ bias
        MC = M @ C
        a = np.linalg.solve(C.T @ MC, C.T @ (F - M @ d))
        udot = C @ a + d
        lam = A_inv.T @ (M[dep_u] @ udot - F[dep_u])
        return np.concatenate([u[ind_q], udot[ind_u]]), u, lam

    # many states ---------------------------------------------------------
    def project_rows(self, ev, Q, r, p, tol=PROJECT_TOL, maxit=PROJECT_MAXIT):
        """Newton on every row, each stopping when converged (as the C loop does)."""
        h, n, dep = self.n_hol, self.n, self.dep_q
        active = np.arange(Q.shape[0])
        evaluations = 0
        for it in range(maxit + 1):
            hol = ev.rows("holonomic", Q[active], Q[active], r, p)
            evaluations += len(active)
            res = hol[:, :h]
            conv = np.abs(res).max(axis=1) <= tol
            active, res, hol = active[~conv], res[~conv], hol[~conv]
            if active.size == 0:
                return it, evaluations
            if it == maxit:
                break
            grad = hol[:, h:].reshape(-1, h, n)[:, :, dep]
            step = np.linalg.solve(grad, -res[:, :, None])[:, :, 0]
            Q[np.ix_(active, dep)] += step
        raise RuntimeError("projection did not converge")

    def state_derivative_rows(self, ev, Y, r, p, q_guess, chunk=10_000):
        out = np.empty_like(Y)
        for start in range(0, Y.shape[0], chunk):
            out[start:start + chunk] = self._rows(ev, Y[start:start + chunk], r, p, q_guess)
        return out

    def _rows(self, ev, Y, r, p, q_guess):
        N, n, m, ni = Y.shape[0], self.n, self.m, self.n_iu
        ind_q, ind_u, dep_u = self.ind_q, self.ind_u, self.dep_u
        Q = np.repeat(np.asarray(q_guess, float)[None, :], N, axis=0)
        Q[:, ind_q] = Y[:, :self.n_iq]
        self.project_rows(ev, Q, r, p)
        A = ev.rows("constraints", Q, Q, r, p).reshape(N, m, n)
        A_inv = np.linalg.inv(A[:, :, dep_u])
        C_dep = -A_inv @ A[:, :, ind_u]
        u_ind = Y[:, self.n_iq:]
        U = np.zeros((N, n))
        U[:, ind_u] = u_ind
        U[:, dep_u] = (C_dep @ u_ind[:, :, None])[:, :, 0]
        E = ev.rows("eom", Q, U, r, p)
        M = E[:, :n * n].reshape(N, n, n)
        F, bias = E[:, n * n:n * n + n], E[:, n * n + n:]
        C = np.zeros((N, n, ni))
        C[:, ind_u, np.arange(ni)] = 1.0
        C[:, dep_u, :] = C_dep
        d = np.zeros((N, n))
        d[:, dep_u] = -(A_inv @ bias[:, :, None])[:, :, 0]
        Ct = C.transpose(0, 2, 1)
        R = Ct @ (M @ C)
        s = (Ct @ (F - (M @ d[:, :, None])[:, :, 0])[:, :, None])
        a = np.linalg.solve(R, s)
        udot = (C @ a)[:, :, 0] + d
        rows = (M[:, dep_u, :] @ udot[:, :, None])[:, :, 0] - F[:, dep_u]
        _lam = (A_inv.transpose(0, 2, 1) @ rows[:, :, None])[:, :, 0]  # as the C computes it
        return np.hstack([U[:, ind_q], udot[:, ind_u]])


class NumpyRHS:
    """f(t, y) for scipy from an evaluator and the numpy reduction (warm-started Newton)."""

    def __init__(self, ev, reduction: NumpyReduction, p, r, q_guess, dtype=float):
        self.ev, self.red = ev, reduction
        self.p, self.r = np.asarray(p, dtype), np.asarray(r, dtype)
        self.q = np.array(q_guess, dtype=dtype)
        self.calls = 0

    def __call__(self, t, y):
        self.calls += 1
        return self.red.state_derivative(self.ev, y, self.r, self.p, self.q)[0]
