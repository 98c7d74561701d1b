"""Exact linearisation of a constrained model about its equilibrium (generic).

The generated ``linear`` function gives, at the steady motion (q0, u0), the
exact first-order terms of M u' = F + A^T lam, A u = 0 (derivatives taken
symbolically at generation time). This module reduces them to the
independent coordinates and speeds with numeric linear algebra — no finite
differences anywhere. With delta for perturbations (u = q'):

    M0 du' = (F_q + G) dq + F_u du + F_r dr + A0^T dlam,  G[:, j] = (dA/dq_j)^T lam0
    A0 du + B dq = 0,  B[:, j] = (dA/dq_j) u0;   H0 dq = 0  (holonomic rows)

Partitioning dq = T dq_i, du = C du_i + D dq_i and eliminating dlam with C^T
(A0 C = 0) gives

    M_red du_i' + C_red du_i + K_red dq_i = F_red dr
    M_red = C^T M0 C,  C_red = C^T (M0 E - F_u) C,
    K_red = C^T [(M0 E - F_u) D - (F_q + G) T],  F_red = C^T F_r,

where E = d(du)/d(dq') places -A_dep^{-1} B in the dependent rows.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import BikemodelsError


@dataclass
class ReducedLinearSystem:
    """M du_i' + C du_i + K dq_i = F dr, plus the kinematics dq_i' = S (C_u du_i + D dq_i)."""

    mass: np.ndarray  # (n_iu, n_iu)
    damping: np.ndarray  # (n_iu, n_iu): velocity terms (gyroscopic, at speed v)
    stiffness: np.ndarray  # (n_iu, n_iq)
    input_matrix: np.ndarray  # (n_iu, n_r)
    independent_coordinates: list
    independent_speeds: list
    speed_map: np.ndarray  # C (n, n_iu): du = C du_i + D dq_i
    coordinate_speed_map: np.ndarray  # D (n, n_iq)
    multipliers: np.ndarray  # lam0: constraint forces in the steady motion


def _blocks(manifest, raw):
    spec = manifest["functions"]["linear"]
    out = {}
    for block in spec["blocks"]:
        size = int(np.prod(block["shape"]))
        out[block["name"]] = raw[block["offset"]:block["offset"] + size].reshape(block["shape"])
    return out


def reduce_linear(manifest, raw) -> ReducedLinearSystem:
    """Reduce the raw output of a model's generated ``linear`` function."""
    sizes = manifest["sizes"]
    n, m, n_hol = sizes["n_q"], sizes["n_constraints"], sizes["n_hol"]
    dep_q, dep_u = manifest["dependent_coordinates"], manifest["dependent_speeds"]
    ind_q = [i for i in range(n) if i not in dep_q]
    ind_u = [i for i in range(n) if i not in dep_u]
    b = _blocks(manifest, raw)
    M0, F0, A0 = b["mass_matrix"], b["forcing"].ravel(), b["constraint_matrix"]
    F_q, F_u, F_r, u0 = b["forcing_dq"], b["forcing_du"], b["forcing_dr"], b["u0"].ravel()
    dA = [b[f"constraint_dq{j}"] for j in range(n)]

    # Steady motion: A0^T lam0 = -F0 must be solvable (u0' = 0).
    lam0, *_ = np.linalg.lstsq(A0.T, -F0, rcond=None)
    residual = np.abs(A0.T @ lam0 + F0).max()
    if residual > 1e-9 * max(1.0, np.abs(F0).max()):
        raise BikemodelsError(f"the linearisation point is not a steady motion "
                              f"(force residual {residual:.3g})")
    G = np.column_stack([dA[j].T @ lam0 for j in range(n)])
    B = np.column_stack([dA[j] @ u0 for j in range(n)])

    H0 = A0[:n_hol]
    T = np.zeros((n, len(ind_q)))
    T[ind_q, np.arange(len(ind_q))] = 1.0
    if n_hol:
        T[dep_q] = -np.linalg.solve(H0[:, dep_q], H0[:, ind_q])
    A_dep = A0[:, dep_u]
    C = np.zeros((n, len(ind_u)))
    C[ind_u, np.arange(len(ind_u))] = 1.0
    C[dep_u] = -np.linalg.solve(A_dep, A0[:, ind_u])
    E = np.zeros((n, n))
    E[dep_u] = -np.linalg.solve(A_dep, B)
    D = E @ T

    inertial = M0 @ E - F_u
    return ReducedLinearSystem(
        mass=C.T @ M0 @ C,
        damping=C.T @ inertial @ C,
        stiffness=C.T @ (inertial @ D - (F_q + G) @ T),
        input_matrix=C.T @ F_r,
        independent_coordinates=ind_q,
        independent_speeds=ind_u,
        speed_map=C,
        coordinate_speed_map=D,
        multipliers=lam0,
    )
