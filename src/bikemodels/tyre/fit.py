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
the largest error below 2.3-3.2 % (minimax, the four grips). This default
fit keeps the tyre odd in kappa (driving = -braking) and is what the shipped
tyre file uses.

The braking-side fit, ``fit_mf_to_burckhardt(..., braking=True)``, removes
that limit by giving up the symmetry. It fits the horizontal shift PHX1
too (:data:`BRAKING_KEYS`), so that kappa = 0 lies on the convex flank of
the curve, kx = kappa + SHx < 0, where it bends as Burckhardt's does; the
vertical shift is not free but tied, SVx = -Fx0(kappa = 0) without it, so
that the free-rolling tyre carries no force: PVX1 (and PVX2, when the shape
depends on load) solved inside every residual. A load-independent shape
(the default: no PDX2, PKX2, PEX2, ...) then has Fx0(0) = 0 at every load,
not only at the fitted ones, and PVX2 = 0. It minimises the largest error:
a least-squares start, then a minimax polish (SLSQP on t with
-t <= r <= t), over braking slips only.

The price is the driving side (kappa > 0). Burckhardt's curves describe
braking only (s = -kappa in [0, 1]), so nothing fits kappa > 0: it is the
continuation of the shifted curve, with a peak Dx + SVx against the braking
peak Dx - SVx, and its own shape. The bend needed at s = 0 comes with the
shift, SVx ~ Kx |SHx|, so accuracy and asymmetry trade off; the fit holds
``|SVx| <= shift_limit mu_peak Fz`` (default :data:`SHIFT_LIMIT` = 0.35).
Largest error over 0 <= s <= 1, % of peak, and driving/braking peak ratio
(bicycle loads, MF 5.2):

    shift_limit       0     0.1   0.2   0.3   0.35  0.5   1.0   None
    good            3.05  2.58  2.20  1.89  1.75  1.40  0.68  0.35
    normal          3.15  2.68  2.29  1.98  1.84  1.48  0.82  0.43
    bad             2.30  1.84  1.48  1.19  1.07  0.77  0.39  0.31
    worst           2.67  2.21  1.83  1.52  1.39  1.06  0.58  0.46
    driving/braking 1.0   1.2   1.4   1.6   1.7   2.0   3.0   3.8-5.7

so 2 % of the peak at all four grips needs shift_limit >= 0.3, a driving
peak 1.6-1.7 times the braking one. Use the braking fit for braking
studies (the BikeSafe stops), not where the wheel drives. PEX4 cannot be
fitted: braking slips (kx < 0) see only PEX1 (1 + PEX4), so a PEX4 in the
template is kept and sets the driving curvature PEX1 (1 - PEX4) alone.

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
           "BICYCLE_LOADS", "SHAPE_KEYS", "BRAKING_KEYS", "SHIFT_LIMIT", "GRIP_KEYS",
           "GRIP_SECTION"]

# Wheel loads a bicycle sees [N]: static front/rear 300-700 N, the front
# wheel up to ~1.2 kN at rear lift-off, the rear unloading towards 0.
BICYCLE_LOADS = (150.0, 300.0, 500.0, 800.0, 1200.0)
SHAPE_KEYS = ("PCX1", "PDX1", "PEX1", "PKX1")
GRIP_KEYS = ("LMUX", "LKX", "LEX", "LCX")
GRIP_SECTION = "BIKEMODELS_GRIPS"
BRAKING_KEYS = SHAPE_KEYS + ("PHX1",)
SHIFT_LIMIT = 0.35  # |SVx| / (mu_peak Fz) allowed in the braking fit (see the module docstring)
_LOAD_KEYS = ("PDX2", "PEX2", "PEX3", "PKX2", "PKX3", "PHX2")  # load-dependent shape terms
_LS_NFEV = 50  # the least-squares stage only starts the minimax polish
_PENALTY = 1e3  # weight of the constraints in the least-squares stage of the braking fit

_BOUNDS = {
    "PCX1": (1.0, 2.0),  # C in [1, 2]: a peak, and no force reversal at large slip
    "PDX1": (0.01, 5.0), "PDX2": (-1.0, 1.0), "PDX3": (-50.0, 50.0),
    "PEX1": (-20.0, 1.0), "PEX2": (-20.0, 20.0), "PEX3": (-20.0, 20.0),
    "PKX1": (0.1, 500.0), "PKX2": (-50.0, 50.0), "PKX3": (-5.0, 5.0),
    "PHX1": (-0.05, 0.05), "PHX2": (-0.05, 0.05), "PVX1": (-0.2, 0.2), "PVX2": (-0.2, 0.2),
    "LMUX": (0.01, 20.0), "LKX": (0.01, 20.0), "LEX": (1e-3, 20.0), "LCX": (0.2, 5.0),
}


@dataclass(repr=False)
class FitResult:
    """Fitted coefficients and how well the fitted tyre matches the curve.
    Its repr is one line: the coefficients, the errors and the outcome."""

    coefficients: dict  # TIR key -> fitted value
    tyre: MagicFormula  # the template with the fitted values
    target: Burckhardt
    fz: np.ndarray
    kappa: np.ndarray
    max_error: float  # max |r| over the grid, fraction of mu_peak
    rms_error: float
    success: bool
    message: str

    def __repr__(self):
        fitted = ", ".join(f"{k}={v:.6g}" for k, v in self.coefficients.items())
        return (f"FitResult({fitted}; max_error={self.max_error:.4f}, "
                f"rms_error={self.rms_error:.4f} (fractions of the peak), "
                f"success={self.success})")


def fit_errors(tyre, target, fz=BICYCLE_LOADS, kappa=None):
    """The fit's relative errors r(kappa, Fz) of the module docstring: how far the
    tyre's Fx0 / Fz lies from the Burckhardt curve, as a fraction of its peak.

    Parameters
    ----------
    tyre : ~bikemodels.tyre.magic_formula.MagicFormula
        The tyre.
    target : Burckhardt or Grip or str
        The curve (a SURFACES or GRIPS name, or a curve or grip).
    fz : array_like, optional
        Vertical loads [N], positive; default :data:`BICYCLE_LOADS`.
    kappa : array_like, optional
        Braking slips in [-1, 0] (ISO-W); default 201 points.

    Returns
    -------
    numpy.ndarray
        Shape (len(fz), len(kappa)), dimensionless.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``surface``, ``fz`` or ``kappa`` when it is not valid.
    """
    curve = surface(target)
    fz, kappa = _grid(fz, kappa)
    fx = tyre.fx0(kappa[None, :], fz[:, None])
    return (fx / fz[:, None] + curve.mu(-kappa)[None, :]) / curve.peak_mu


def fit_mf_to_burckhardt(tyre, target, keys=None, fz=BICYCLE_LOADS, kappa=None,
                         bounds=None, braking=False, shift_limit=SHIFT_LIMIT) -> FitResult:
    """Fit Magic Formula coefficients to a Burckhardt adhesion-slip curve.

    ``braking=False`` (default): least squares of the coefficients ``keys``
    (default :data:`SHAPE_KEYS`) over ``kappa`` (default 201 points in
    [-1, 0]); with the template's shifts at zero the tyre stays odd in kappa.

    ``braking=True``: the braking-side fit of the module docstring. ``keys``
    (default :data:`BRAKING_KEYS`: the shape and PHX1; not PVX1, PVX2 or
    PEX4) are fitted; PVX1 (and PVX2 if the shape depends on load) are not
    free but solved so that Fx0(kappa = 0) = 0 at every load, and are
    returned with them; the largest error is minimised (least-squares
    start, then a minimax polish), holding the vertical shift to
    ``|SVx| <= shift_limit mu_peak Fz`` (None: no limit but the PHX1
    bounds). The default ``kappa`` grid is 201 points in [-1, 0] and 251 in
    [-0.25, 0], where the error changes fastest. The driving side
    (kappa > 0) is NOT fitted and not symmetric: Burckhardt's curves
    describe braking only, and the shifts that let the curve bend at
    kappa = 0 give a driving peak of about (1 + 2 shift_limit) times the
    braking peak. A template with load-dependent shape terms (PDX2, PKX2,
    PKX3, PEX2, PEX3, PHX2) must have them in ``keys`` (or at 0).

    Parameters
    ----------
    tyre : ~bikemodels.tyre.magic_formula.MagicFormula
        The template: its other coefficients are kept.
    target : Burckhardt or Grip or str
        The curve (a SURFACES or GRIPS name, or a curve or grip).
    keys : iterable of str, optional
        The TIR coefficients to fit.
    fz : array_like, optional
        Vertical loads [N], positive; default :data:`BICYCLE_LOADS`.
    kappa : array_like, optional
        Braking slips in [-1, 0] (ISO-W).
    bounds : dict, optional
        ``{key: (lo, hi)}`` over the defaults of the fit.
    braking : bool, optional
        The braking-side minimax fit (above).
    shift_limit : float or None, optional
        Bound of the vertical shift, a fraction of mu_peak Fz.

    Returns
    -------
    FitResult
        The fitted coefficients, the fitted tyre, and the largest and RMS
        errors (fractions of the peak).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``tyre``, ``surface``, ``keys``, ``fz`` or ``kappa`` when it is
        not valid.
    """
    if braking:
        return _fit_braking(tyre, target, BRAKING_KEYS if keys is None else keys, fz, kappa,
                            bounds, shift_limit)
    if keys is None:
        keys = SHAPE_KEYS
    from scipy.optimize import least_squares  # scipy only where fitting is done

    if not isinstance(tyre, MagicFormula):
        raise ParameterError("tyre", "must be a MagicFormula (the template to fit)")
    curve = surface(target)
    fz, kappa = _grid(fz, kappa)
    keys, lower, upper = _keys_and_bounds(keys, bounds)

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


def _keys_and_bounds(keys, bounds):
    keys = tuple(k.upper() for k in keys)
    if not keys:
        raise ParameterError("keys", "name at least one coefficient to fit")
    limits = dict(_BOUNDS, **{k.upper(): v for k, v in (bounds or {}).items()})
    lower = np.array([limits.get(k, (-np.inf, np.inf))[0] for k in keys])
    upper = np.array([limits.get(k, (-np.inf, np.inf))[1] for k in keys])
    return keys, lower, upper


def _fit_braking(tyre, target, keys, fz, kappa, bounds, shift_limit) -> FitResult:
    """The braking-side minimax fit (``fit_mf_to_burckhardt(braking=True)``)."""
    from scipy.optimize import least_squares, minimize

    if not isinstance(tyre, MagicFormula):
        raise ParameterError("tyre", "must be a MagicFormula (the template to fit)")
    curve = surface(target)
    if kappa is None:
        kappa = -np.unique(np.concatenate([np.linspace(0.0, 1.0, 201),
                                           np.linspace(0.0, 0.25, 251)]))[::-1]
    fz, kappa = _grid(fz, kappa)
    keys, lower, upper = _keys_and_bounds(keys, bounds)
    for key in keys:
        if key in ("PVX1", "PVX2"):
            raise ParameterError(key, "is solved from Fx0(kappa = 0) = 0 in the braking fit; "
                                      "do not list it in keys")
        if key == "PEX4":
            raise ParameterError(key, "braking slips see only PEX1 (1 + PEX4), so braking data "
                                      "cannot fix PEX4; set it in the template instead")
    if shift_limit is not None and not (np.isfinite(shift_limit) and shift_limit >= 0.0):
        raise ParameterError("shift_limit", f"must be None or a non-negative fraction of the "
                                            f"peak, got {shift_limit!r}")
    c = tyre.coefficients
    if c["LVX"] == 0.0:
        raise ParameterError("LVX", "is zero, so no vertical shift can give Fx0(0) = 0")
    # PVX2 is tied too where the shape may depend on load (else it is 0 and
    # Fx0(0) = 0 holds at every load, not only at the fitted ones).
    fixed = [k for k in _LOAD_KEYS if c[k] != 0.0 and k not in keys]
    if fixed and len(fz) > 2:
        raise ParameterError(fixed[0], "the template's load-dependent shape term would leave "
                                       "Fx0(kappa = 0) != 0 at some load in the braking fit; "
                                       "fit it too (list it in keys) or set it to 0")
    tied = ("PVX1", "PVX2") if any(k in keys or c[k] != 0.0 for k in _LOAD_KEYS) else ("PVX1",)

    kappa0 = np.append(kappa, 0.0)  # the last column: free rolling
    # A load-independent shape gives the same Fx0 / Fz at every load (but
    # for EPS_X): fit at one load then, and report the errors at all.
    all_fz, fz = fz, (fz if len(tied) == 2 else fz[:1])

    def solve(x, fz=fz):
        """The tyre for the coefficients x with the tied PVX solved, its
        errors r (loads x slips, fraction of peak), SVx / (mu_peak Fz) and
        the remaining Fx0(0) / (mu_peak Fz)."""
        goal = -curve.mu(-kappa)[None, :] * fz[:, None]  # Fx of the curve [N]
        scale = curve.peak_mu * fz  # N per unit of error
        free = tyre.with_coefficients(**dict(zip(keys, x)), PVX1=0.0, PVX2=0.0)
        terms = free.with_coefficients(PVX1=1.0).terms(kappa0[None, :], fz[:, None])
        unit = terms.svx[:, 0]  # SVx per unit PVX1: Fz LVX LMUX'
        f0 = terms.fx0[:, -1] - unit  # Fx0(0) without the shift
        basis = unit[:, None] if len(tied) == 1 else np.column_stack(
            [unit, unit * terms.dfz[:, 0]])
        pv = np.linalg.lstsq(basis, -f0, rcond=None)[0]
        svx = basis @ pv
        fx = terms.fx0 - unit[:, None] + svx[:, None]
        shifts = dict({"PVX2": 0.0}, **dict(zip(tied, (float(v) for v in pv))))
        return shifts, (fx[:, :-1] - goal) / scale[:, None], svx / scale, fx[:, -1] / scale

    def penalised(x):  # least-squares stage: errors plus stiff penalties
        _, r, sv, zero = solve(x)
        over = 0.0 * sv if shift_limit is None else np.maximum(np.abs(sv) - shift_limit, 0.0)
        return np.concatenate([r.ravel(), _PENALTY * over, _PENALTY * zero])

    load_keys = [k for k in keys if k in _LOAD_KEYS]
    if load_keys and len(load_keys) < len(keys):
        # Start from the fit without load dependence (Burckhardt's curves
        # have none): it meets Fx0(0) = 0 exactly, so the polish can only improve it.
        flat = _fit_braking(tyre.with_coefficients(**{k: 0.0 for k in load_keys}),
                            target, [k for k in keys if k not in load_keys], all_fz, kappa,
                            bounds, shift_limit)
        start = np.array([flat.coefficients.get(k, 0.0) for k in keys])
        best = _Start(_clip(start, lower, upper), flat.success, f"the fit without load "
                                                                 f"dependence ({flat.message})")
    else:
        best = None
        for start in _braking_starts(tyre, curve, keys, shift_limit):
            result = least_squares(penalised, _clip(start, lower, upper), bounds=(lower, upper),
                                   x_scale="jac", max_nfev=_LS_NFEV)
            if best is None or result.cost < best.cost:
                best = result
        # Capped at _LS_NFEV on purpose (status 0): it only starts the polish.
        how = (f"stopped after at most {_LS_NFEV} evaluations, as intended" if best.status == 0
               else best.message)
        best = _Start(best.x, best.status >= 0, f"a least-squares start ({how})")

    # Minimax polish: minimise t subject to -t <= r <= t, |SVx| <= limit and
    # Fx0(0) = 0 (SLSQP on u = x / x_scale; the PHX1... bounds kept).
    x_scale = np.maximum(np.abs(best.x), 1e-2)
    cache = {}

    def at(z):
        key = z.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = solve(z[:-1] * x_scale)
        return cache[key]

    def inequalities(z):
        _, r, sv, _ = at(z)
        r = r.ravel()
        parts = [z[-1] - r, z[-1] + r]
        if shift_limit is not None:
            parts += [shift_limit - sv, shift_limit + sv]
        return np.concatenate(parts)

    constraints = [{"type": "ineq", "fun": inequalities}]
    if len(tied) == 2 and len(fz) > 2:  # else Fx0(0) = 0 holds by construction
        constraints.append({"type": "eq", "fun": lambda z: at(z)[3]})
    z0 = np.append(best.x / x_scale, np.max(np.abs(solve(best.x)[1])))
    box = [(lo / s if np.isfinite(lo) else None, hi / s if np.isfinite(hi) else None)
           for lo, hi, s in zip(lower, upper, x_scale)] + [(0.0, None)]
    polish = minimize(lambda z: z[-1], z0, method="SLSQP", bounds=box, constraints=constraints,
                      options={"maxiter": 50 if load_keys else 300, "ftol": 1e-10})
    x, success = best.x, best.success
    candidate = np.clip(polish.x[:-1] * x_scale, lower, upper)
    if _acceptable(solve(candidate), shift_limit) and (
            np.max(np.abs(solve(candidate)[1])) < np.max(np.abs(solve(x)[1]))
            or not _acceptable(solve(x), shift_limit)):
        x, success = candidate, polish.success
        message = f"minimax polish: {polish.message}, from {best.message}"
    else:
        message = (f"{best.message[0].upper()}{best.message[1:]}; the minimax polish was no "
                   f"better and is not used ({polish.message})")

    pv, errors, _, _ = solve(x, all_fz)
    fitted = dict(zip(keys, (float(v) for v in x)), **pv)
    return FitResult(fitted, tyre.with_coefficients(**fitted), curve, all_fz, kappa,
                     float(np.max(np.abs(errors))), float(np.sqrt(np.mean(errors ** 2))),
                     bool(success), message)


@dataclass
class _Start:
    x: np.ndarray
    success: bool
    message: str


def _acceptable(solution, shift_limit):
    """Within the shift limit and with Fx0(0) = 0 (to rounding)?"""
    _, _, sv, zero = solution
    return bool(np.all(np.abs(zero) <= 1e-10) and (
        shift_limit is None or np.all(np.abs(sv) <= shift_limit + 1e-9)))


def _braking_starts(tyre, curve, keys, shift_limit):
    """Start points of the braking fit: those of :func:`_starts`, with PHX1
    (when fitted) set to the shift whose SVx is about the limit, Kx |SHx|
    ~ shift_limit mu_peak (or -0.01 with no limit)."""
    shx = -0.01 if shift_limit is None else -shift_limit * curve.peak_mu / curve.initial_slope
    for i, start in enumerate(_starts(tyre, curve, keys)):
        if "PHX1" in keys:
            start[keys.index("PHX1")] = shx
        if i:  # the curve's guess: no load dependence, as Burckhardt's curves have none
            for key in _LOAD_KEYS:
                if key in keys:
                    start[keys.index(key)] = 0.0
        yield start


def _clip(x, lower, upper):
    width = np.where(np.isfinite(upper - lower), upper - lower, 1.0)
    return np.clip(x, lower + 1e-6 * width, upper - 1e-6 * width)  # strictly feasible


def grip_scaling(tyre, grip, fz=BICYCLE_LOADS) -> dict:
    """The scaling factors that make a tyre follow a road grip.

    Taken from the property file's ``[BIKEMODELS_GRIPS]`` section (keys
    ``GOOD_LMUX`` ...) if it has them, else fitted to the grip's Burckhardt
    curve over ``fz`` (with Cx = PCX1 LCX kept in [1, 2]).

    Parameters
    ----------
    tyre : ~bikemodels.tyre.magic_formula.MagicFormula
        The tyre.
    grip : str or Grip
        A :data:`~bikemodels.tyre.burckhardt.GRIPS` name or a grip.
    fz : array_like, optional
        Vertical loads [N] of the fit; default :data:`BICYCLE_LOADS`.

    Returns
    -------
    dict
        ``{"LMUX": ..., "LKX": ..., "LEX": ..., "LCX": ...}`` (dimensionless).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``grip`` (unknown) or ``fz`` (not positive loads).
    """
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
