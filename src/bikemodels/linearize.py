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
    """The linearised equations of the independent coordinates and speeds.

    M du_i' + C du_i + K dq_i = F dr, with the kinematics du = C_u du_i + D dq_i
    of all speeds (see the module docstring). Units follow the model's
    coordinates (m, rad) and inputs (N, N m).

    Attributes
    ----------
    mass : numpy.ndarray
        M, (n_iu, n_iu).
    damping : numpy.ndarray
        C, (n_iu, n_iu): velocity terms (gyroscopic, at the linearisation speed).
    stiffness : numpy.ndarray
        K, (n_iu, n_iq).
    input_matrix : numpy.ndarray
        F, (n_iu, n_r).
    independent_coordinates : list of int
        Indices of the independent coordinates in the model's order.
    independent_speeds : list of int
        Indices of the independent speeds in the model's order.
    speed_map : numpy.ndarray
        C_u, (n, n_iu).
    coordinate_speed_map : numpy.ndarray
        D, (n, n_iq).
    multipliers : numpy.ndarray
        lam0: the constraint forces of the steady motion (N for the contact
    constraints).
    """

    mass: np.ndarray  # (n_iu, n_iu)
    damping: np.ndarray  # (n_iu, n_iu): velocity terms (gyroscopic, at speed v)
    stiffness: np.ndarray  # (n_iu, n_iq)
    input_matrix: np.ndarray  # (n_iu, n_r)
    independent_coordinates: list
    independent_speeds: list
    speed_map: np.ndarray  # C (n, n_iu): du = C du_i + D dq_i
    coordinate_speed_map: np.ndarray  # D (n, n_iq)
    multipliers: np.ndarray  # lam0: constraint forces in the steady motion


class LinearLayout:
    """Where each block sits in the raw ``linear`` output, and the partition into
    dependent and independent coordinates and speeds.

    Parameters
    ----------
    manifest : dict
        The model's generated manifest
        (:func:`bikemodels.casadi_functions.load_manifest`).
    """

    def __init__(self, manifest):
        sizes = manifest["sizes"]
        self.n, self.m, self.n_hol = sizes["n_q"], sizes["n_constraints"], sizes["n_hol"]
        self.dep_q, self.dep_u = manifest["dependent_coordinates"], manifest["dependent_speeds"]
        self.ind_q = [i for i in range(self.n) if i not in self.dep_q]
        self.ind_u = [i for i in range(self.n) if i not in self.dep_u]
        blocks = {b["name"]: b for b in manifest["functions"]["linear"]["blocks"]}
        self.slices = {name: (slice(b["offset"], b["offset"] + int(np.prod(b["shape"]))),
                              tuple(b["shape"])) for name, b in blocks.items()}
        # The n blocks dA/dq_j are emitted back to back: one (n, m, n) view.
        first = blocks["constraint_dq0"]["offset"]
        self.dA = slice(first, first + self.n * self.m * self.n)

    def block(self, raw, name):
        """One named block of the raw output.

        Parameters
        ----------
        raw : numpy.ndarray
            The flat output of the generated ``linear`` function.
        name : str
            The block's name in the manifest (e.g. ``mass_matrix``).

        Returns
        -------
        numpy.ndarray
            A view of the block in its shape (row-major).
        """
        where, shape = self.slices[name]
        return raw[where].reshape(shape)


_LAYOUTS = {}


def layout(manifest) -> LinearLayout:
    """The :class:`LinearLayout` of a model, built once per model and source hash.

    Parameters
    ----------
    manifest : dict
        The model's generated manifest.

    Returns
    -------
    LinearLayout
    """
    key = (manifest["model"], manifest["source_hash"])
    if key not in _LAYOUTS:
        _LAYOUTS[key] = LinearLayout(manifest)
    return _LAYOUTS[key]


def reduce_linear(manifest, raw) -> ReducedLinearSystem:
    """Reduce the raw output of a model's generated ``linear`` function to the
    independent coordinates and speeds (exactly; no finite differences).

    Parameters
    ----------
    manifest : dict
        The model's generated manifest.
    raw : numpy.ndarray
        The flat output of ``linear`` at a steady motion (q0, u0).

    Returns
    -------
    ReducedLinearSystem

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If the point is not a steady motion (the constraint forces cannot
        balance the forcing; the residual is given in N).
    """
    lay = layout(manifest)
    n, m, n_hol = lay.n, lay.m, lay.n_hol
    dep_q, dep_u, ind_q, ind_u = lay.dep_q, lay.dep_u, lay.ind_q, lay.ind_u
    M0, A0 = lay.block(raw, "mass_matrix"), lay.block(raw, "constraint_matrix")
    F0, u0 = lay.block(raw, "forcing").ravel(), lay.block(raw, "u0").ravel()
    F_q, F_u, F_r = (lay.block(raw, k) for k in ("forcing_dq", "forcing_du", "forcing_dr"))
    dA = raw[lay.dA].reshape(n, m, n)  # dA[j] = dA/dq_j

    # Steady motion: A0^T lam0 = -F0 must hold in every row (u0' = 0); the
    # dependent rows determine lam0, the others check it.
    A_dep = A0[:, dep_u]
    lam0 = np.linalg.solve(A_dep.T, -F0[dep_u])
    residual = np.abs(A0.T @ lam0 + F0).max()
    if residual > 1e-9 * max(1.0, np.abs(F0).max()):
        raise BikemodelsError(f"the linearisation point is not a steady motion "
                              f"(force residual {residual:.3g})")
    G = np.einsum("jki,k->ij", dA, lam0)  # G[:, j] = dA_j^T lam0
    B = np.einsum("jkl,l->kj", dA, u0)  # B[:, j] = dA_j u0

    T = np.zeros((n, len(ind_q)))
    T[ind_q, np.arange(len(ind_q))] = 1.0
    if n_hol:
        H0 = A0[:n_hol]
        T[dep_q] = -np.linalg.solve(H0[:, dep_q], H0[:, ind_q])
    C = np.zeros((n, len(ind_u)))
    C[ind_u, np.arange(len(ind_u))] = 1.0
    E = np.zeros((n, n))
    solved = np.linalg.solve(A_dep, np.hstack([A0[:, ind_u], B]))
    C[dep_u] = -solved[:, :len(ind_u)]
    E[dep_u] = -solved[:, len(ind_u):]
    D = E @ T

    inertial = M0 @ E - F_u
    CT = C.T
    return ReducedLinearSystem(
        mass=CT @ M0 @ C,
        damping=CT @ inertial @ C,
        stiffness=CT @ (inertial @ D - (F_q + G) @ T),
        input_matrix=CT @ F_r,
        independent_coordinates=ind_q,
        independent_speeds=ind_u,
        speed_map=C,
        coordinate_speed_map=D,
        multipliers=lam0,
    )
