"""Vertical tyre force: a radial spring and damper that can push but never pull.

    Fz = max(0, c_z * delta + d_z * delta_dot)    while delta > 0 (in contact)
    Fz = 0                                         when delta <= 0 (lifted off)

``delta`` is the radial deflection, unloaded radius minus the height of the
wheel centre above the road. The damper alone may not pull the wheel down
while it rebounds: the force is clipped at zero, the usual unilateral
contact (the paper's tyre: c_z = 200 kN/m, d_z = 1 kN s/m, Maier et al. 2017
Table 2).
"""
from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ._checks import finite as _finite

__all__ = ["vertical_force", "deflection"]


def vertical_force(deflection, deflection_rate, stiffness, damping):
    """The vertical tyre force of a radial spring and damper that can push but
    never pull, broadcast over the inputs.

    Parameters
    ----------
    deflection : float or array_like
        Radial deflection [m], positive when compressed.
    deflection_rate : float or array_like
        Its rate [m/s].
    stiffness : float or array_like
        Radial stiffness c_z [N/m], > 0.
    damping : float or array_like
        Radial damping d_z [N s/m], >= 0.

    Returns
    -------
    fz : numpy.ndarray
        Vertical force [N], >= 0; exactly 0 where the wheel has lifted off.
    in_contact : numpy.ndarray of bool
        False where the deflection is <= 0.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the argument that is not finite, a stiffness that is not
        positive, a negative damping, or ``deflection`` when the force
        overflows.
    """
    delta = _finite("deflection", deflection)
    rate = _finite("deflection_rate", deflection_rate)
    k = _finite("stiffness", stiffness)
    d = _finite("damping", damping)
    if np.any(k <= 0.0):
        raise ParameterError("stiffness", "vertical stiffness must be positive (N/m)")
    if np.any(d < 0.0):
        raise ParameterError("damping", "vertical damping must not be negative (N s/m)")
    in_contact = delta > 0.0
    with np.errstate(all="ignore"):
        fz = np.where(in_contact, np.maximum(k * delta + d * rate, 0.0), 0.0)
    if not np.all(np.isfinite(fz)):
        raise ParameterError("deflection", "stiffness x deflection + damping x rate overflows "
                                           "(beyond 1e308 N): no tyre deflects so far so fast")
    return fz, in_contact


def deflection(centre_height, unloaded_radius):
    """The radial deflection of a wheel above a flat road, R0 - h.

    Parameters
    ----------
    centre_height : float or array_like
        Height of the wheel centre above the road [m].
    unloaded_radius : float
        Unloaded radius R0 [m], > 0.

    Returns
    -------
    float or numpy.ndarray
        Deflection [m]; negative when the wheel is in the air.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``unloaded_radius`` if it is not a positive length, or
        ``centre_height`` if it is not finite.
    """
    r0 = float(unloaded_radius)
    if not (np.isfinite(r0) and r0 > 0.0):
        raise ParameterError("unloaded_radius", f"must be a positive length, got {r0!r}")
    return r0 - _finite("centre_height", centre_height)

