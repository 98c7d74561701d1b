"""Which parameters the exported start state depends on.

The start state is solved at export (static equilibrium and steady rolling
for the braking model, upright running for the Whipple bicycle) with scipy,
which the FMU does not carry. A parameter whose change would leave that
state no longer the one solved for is structural: fixed at export. The
others (a brake's gain when the brakes are off, the gravity of an upright
bicycle) may be tuned in the FMU at any time.

A parameter counts as structural when nudging it moves the state derivative
at the start state, or the dependent coordinates and speeds completed from
it: exact comparisons, since a parameter that does not enter there leaves
every bit unchanged.
"""
from __future__ import annotations

import numpy as np

NUDGE = 1e-3  # relative (absolute for values below 1)


def structural_parameters(native, y0, q0, p, r) -> list:
    """Which parameters the start depends on (see the module), each nudged
    by NUDGE both ways.

    Parameters
    ----------
    native : object
        The model's native module (its ``state_derivative``).
    y0 : numpy.ndarray
        The reduced start state.
    q0 : numpy.ndarray
        Its full coordinates (the warm start of the completion).
    p : array_like
        The parameter vector (SI units).
    r : array_like
        The inputs at the start.

    Returns
    -------
    list of bool
        Per parameter: True if structural (fixed at export).
    """
    reference = _start(native, y0, q0, p, r)
    flags = []
    for k in range(len(p)):
        moved = False
        for sign in (1.0, -1.0):
            nudged = np.array(p, dtype=float)
            nudged[k] += sign * NUDGE * max(abs(nudged[k]), 1.0)
            try:
                moved = moved or any(not np.array_equal(a, b) for a, b in
                                     zip(_start(native, y0, q0, nudged, r), reference))
            except ValueError:  # the model does not evaluate there: it depends on it
                moved = True
        flags.append(moved)
    return flags


def _start(native, y0, q0, p, r):
    ydot, q, u, _ = native.state_derivative(y0, p, r, q0)
    return ydot, q, u
