"""Absolute tolerances per state of the reduced braking state [q_ind, u_ind, x].

Shared by the manoeuvre's integrators (CVODE, the scipy baseline) and the
fixed-step plant's step control.
"""
from __future__ import annotations

import numpy as np

# A speed error du held for SPEED_TIME moves a coordinate by du SPEED_TIME,
# so speeds get atol / SPEED_TIME (the same position error as the
# coordinates' atol). 10 ms: the fastest modes the run resolves (tyre, fork,
# rider joints, tens of Hz). Coordinates and the tyres' transient slips keep
# atol. At atol 1e-8 this halves CVODE's steps in the lock-up run (the
# rider's joint rates near zero were held to 1e-8 rad/s);
# bench/bench_braking.py measures it against the scalar atol.
SPEED_TIME = 0.01  # s


def absolute_tolerances(model, atol: float) -> np.ndarray:
    """The absolute tolerance of each entry of ``model``'s reduced state
    [q_ind, u_ind, x]: ``atol`` for coordinates and first-order states,
    ``atol / SPEED_TIME`` for speeds (the same position error).

    Parameters
    ----------
    model : BrakingModel
        The model (its independent coordinates and speeds, ``n_x``).
    atol : float
        The coordinates' tolerance [m or rad].

    Returns
    -------
    numpy.ndarray
        One tolerance per reduced state entry.
    """
    nq, nu = len(model.ind_q), len(model.ind_u)
    out = np.full(nq + nu + model.n_x, float(atol))
    out[nq:nq + nu] = atol / SPEED_TIME
    return out
