"""Fit Magic Formula longitudinal coefficients to a Burckhardt curve.

Maier et al. (2017) adapted a motorcycle MF-Tyre data set to a bicycle by
matching Burckhardt curves "for typical bicycle stationary and transient
wheel loads". :func:`fit_mf_to_burckhardt` does the same with scipy's least
squares: over a grid of braking slips kappa in [-1, 0] and wheel loads Fz it
minimises

    r(kappa, Fz) = (Fx0(kappa, Fz) / Fz + mu_B(-kappa)) / mu_B,peak

i.e. the error in units of the curve's peak adhesion, varying the chosen
coefficients (TIR key names) of a template tyre and keeping the rest.

A limit worth knowing: with its shifts at zero the Magic Formula is odd in
kappa, so it has no quadratic term at kappa = 0, while Burckhardt's
``c1 (1 - exp(-c2 s))`` bends at once (mu'' = -c1 c2^2). The best least
squares fit therefore misses by 4-6 % of the peak near s = 0.01-0.03 and
fits to about 1-1.6 % RMS over 0 <= s <= 1; no choice of B, C, D, E brings
the largest error below about 2.3 % (minimax). Fitting the shifts SHx and
SVx would close the gap only with shifts that make driving and braking
differ by tens of percent, so they are not fitted by default.

:func:`grip_scaling` turns a tyre into one of the road grips through its
scaling factors (LMUX, the grip knob, with LKX, LEX and LCX for the shape),
reading them from a ``[BIKEMODELS_GRIPS]`` section when the file has one.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .burckhardt import GRIPS, Burckhardt, Grip, surface
from .magic_formula import MagicFormula

__all__ = ["fit_mf_to_burckhardt", "grip_scaling", "FitResult", "fit_errors",
           "BICYCLE_LOADS", "SHAPE_KEYS", "GRIP_KEYS", "GRIP_SECTION"]

# Wheel loads a bicycle sees [N]: static front/rear 300-700 N, the front
# wheel up to ~1.2 kN at rear lift-off, the rear unloading towards 0.
BICYCLE_LOADS = (150.0, 300.0, 500.0, 800.0, 1200.0)
SHAPE_KEYS = ("PCX1", "PDX1", "PEX1", "PKX1")
GRIP_KEYS = ("LMUX", "LKX", "LEX", "LCX")
GRIP_SECTION = "BIKEMODELS_GRIPS"

_BOUNDS = {
    "PCX1": (1.0, 2.0),  # C in [1, 2]: a peak, and no force reversal at large slip
    "PDX1": (0.01, 5.0), "PDX2": (-1.0, 1.0), "PDX3": (-50.0, 50.0),
    "PEX1": (-20.0, 1.0), "PEX2": (-20.0, 20.0), "PEX3": (-20.0, 20.0),
    "PKX1": (0.1, 500.0), "PKX2": (-50.0, 50.0), "PKX3": (-5.0, 5.0),
    "PHX1": (-0.05, 0.05), "PHX2": (-0.05, 0.05), "PVX1": (-0.2, 0.2), "PVX2": (-0.2, 0.2),
    "LMUX": (0.01, 20.0), "LKX": (0.01, 20.0), "LEX": (1e-3, 20.0), "LCX": (0.2, 5.0),
}


@dataclass
class FitResult:
    """Fitted coefficients and how well the fitted tyre matches the curve."""

    coefficients: dict  # TIR key -> fitted value
    tyre: MagicFormula  # the template with the fitted values
    target: Burckhardt
    fz: np.ndarray
    kappa: np.ndarray
    max_error: float  # max |r| over the grid, fraction of mu_peak
    rms_error: float
    success: bool
    message: str


def fit_errors(tyre, target, fz=BICYCLE_LOADS, kappa=None):
    """r(kappa, Fz) of the module docstring, shape (len(fz), len(kappa))."""
    curve = surface(target)
    fz, kappa = _grid(fz, kappa)
    fx = tyre.fx0(kappa[None, :], fz[:, None])
    return (fx / fz[:, None] + curve.mu(-kappa)[None, :]) / curve.peak_mu


def fit_mf_to_burckhardt(tyre, target, keys=SHAPE_KEYS, fz=BICYCLE_LOADS, kappa=None,
                         bounds=None) -> FitResult:
    """Least-squares fit of the coefficients ``keys`` of ``tyre`` (a
    MagicFormula used as template) to the Burckhardt curve ``target`` (a
    Burckhardt, a Grip, or a SURFACES/GRIPS name) over the loads ``fz`` [N]
    and braking slips ``kappa`` (default 201 points in [-1, 0])."""
    from scipy.optimize import least_squares  # scipy only where fitting is done

    if not isinstance(tyre, MagicFormula):
        raise ParameterError("tyre", "must be a MagicFormula (the template to fit)")
    curve = surface(target)
    fz, kappa = _grid(fz, kappa)
    keys = tuple(k.upper() for k in keys)
    if not keys:
        raise ParameterError("keys", "name at least one coefficient to fit")
    limits = dict(_BOUNDS, **{k.upper(): v for k, v in (bounds or {}).items()})
    lower = np.array([limits.get(k, (-np.inf, np.inf))[0] for k in keys])
    upper = np.array([limits.get(k, (-np.inf, np.inf))[1] for k in keys])

    target = -curve.mu(-kappa)[None, :] * fz[:, None]  # Fx of the curve [N]
    scale = curve.peak_mu * fz[:, None]

    def residuals(x):
        fx = tyre.with_coefficients(**dict(zip(keys, x))).fx0(kappa[None, :], fz[:, None])
        return ((fx - target) / scale).ravel()

    width = np.where(np.isfinite(upper - lower), upper - lower, 1.0)
    inner_lower, inner_upper = lower + 1e-6 * width, upper - 1e-6 * width  # strictly feasible

    best = None
    for start in _starts(tyre, curve, keys):
        x0 = np.clip(start, inner_lower, inner_upper)
        result = least_squares(residuals, x0, bounds=(lower, upper), x_scale="jac")
        if best is None or result.cost < best.cost:
            best = result
    fitted = dict(zip(keys, (float(v) for v in best.x)))
    errors = best.fun
    return FitResult(fitted, tyre.with_coefficients(**fitted), curve, fz, kappa,
                     float(np.max(np.abs(errors))), float(np.sqrt(np.mean(errors ** 2))),
                     bool(best.success), str(best.message))


def grip_scaling(tyre, grip, fz=BICYCLE_LOADS) -> dict:
    """Scaling factors {LMUX, LKX, LEX, LCX} that make ``tyre`` follow the
    road ``grip`` (a GRIPS name or a Grip). Taken from the property file's
    ``[BIKEMODELS_GRIPS]`` section (keys ``GOOD_LMUX`` ...) if it has them,
    else fitted to the grip's Burckhardt curve over ``fz``."""
    if isinstance(grip, str):
        if grip not in GRIPS:
            raise ParameterError("grip", f"unknown grip {grip!r}; known: {', '.join(GRIPS)}")
        grip = GRIPS[grip]
    if not isinstance(grip, Grip):
        raise ParameterError("grip", "must be a GRIPS name or a Grip")
    stored = _stored_scaling(tyre, grip.name)
    if stored is not None:
        return stored
    pcx1 = tyre.coefficients["PCX1"]  # keep Cx = PCX1 LCX in [1, 2], as for PCX1
    return fit_mf_to_burckhardt(tyre, grip, keys=GRIP_KEYS, fz=fz,
                                bounds={"LCX": (1.0 / pcx1, 2.0 / pcx1)}).coefficients


def _stored_scaling(tyre, name):
    props = tyre.props
    if props is None or props.section(GRIP_SECTION) is None:
        return None
    keys = [f"{name.upper()}_{k}" for k in GRIP_KEYS]
    if not all(props.has(k, section=GRIP_SECTION) for k in keys):
        return None
    return {k: props.number(f"{name.upper()}_{k}", section=GRIP_SECTION) for k in GRIP_KEYS}


def _grid(fz, kappa):
    fz = np.atleast_1d(np.asarray(fz, dtype=float))
    if fz.ndim != 1 or not np.all(np.isfinite(fz)) or np.any(fz <= 0.0):
        raise ParameterError("fz", "loads must be a 1-D list of positive finite values (N)")
    kappa = np.linspace(-1.0, 0.0, 201) if kappa is None else np.atleast_1d(
        np.asarray(kappa, dtype=float))
    if not np.all(np.isfinite(kappa)) or np.any((kappa < -1.0) | (kappa > 0.0)):
        raise ParameterError("kappa", "braking slips must lie in [-1, 0]")
    return fz, kappa


def _starts(tyre, curve, keys):
    """Start points: the template's values and, for the shape coefficients,
    values read off the curve (D from its peak, C from its sliding ratio,
    the slip stiffness from its initial slope)."""
    c = tyre.coefficients
    yield np.array([c[k] for k in keys], dtype=float)
    guess = {"PDX1": curve.peak_mu / c["LMUX"], "PKX1": 0.7 * curve.initial_slope / c["LKX"],
             "PEX1": 0.5, "PCX1": 2.0 - 2.0 / np.pi * np.arcsin(curve.sliding_mu / curve.peak_mu)}
    if any(k in guess for k in keys):
        yield np.array([guess.get(k, c[k]) for k in keys], dtype=float)
