"""Stability of the linearised bicycle over speed: modes and critical speeds.

Downstream of the four matrices of ``M q'' + v C1 q' + (g K0 + v^2 K2) q = f``
(Meijaard et al. 2007), ``q = [phi, delta]`` (roll, steer). Everything here
works for any M, C1, K0, K2 (benchmark, measured bicycles, crowned tyres).

Conventions
-----------
* State order ``[phi, delta, phidot, deltadot]`` (as BicycleParameters).
* Eigenvalues at one speed are sorted by real part descending, then
  imaginary part descending (conjugate pair: ``+imag`` first). Real roots
  have an imaginary part of exactly 0.
* Stable means every real part is strictly negative.

Mode labels (``label_modes``), per speed, for a path of increasing speeds:

* one complex pair: it is the **weave**; of the two real roots the larger
  is **capsize**, the smaller (fast, strongly negative) is **caster**;
* no complex pair (below the weave-birth speed, e.g. at v = 0): the weave
  is the two real roots that merge into the weave pair, as Meijaard and
  BicycleParameters draw them: the neighbours in sorted order whose mean is
  closest to the weave real part at the adjacent speed (followed from the
  nearest speed with a complex pair; if there is none anywhere, the two
  largest). Of the other two, the larger is capsize, the smaller caster;
* two complex pairs (not the Whipple pattern): the pair continuing the
  weave is weave, the other pair is **other**.

The two weave roots are ``weave_1`` (the first in sort order: larger real
part, or ``+imag``) and ``weave_2``. Negative speeds are labelled apart
from non-negative ones (reversing the speed negates every eigenvalue). The
rule assumes the first complex pair to appear is the weave; a bicycle whose
capsize and caster roots merge into a pair while the weave is still real
would be mislabelled.

:func:`analyse` labels on an internal scan (steps of at most
:data:`SCAN_STEP` = 1 cm/s, through every requested speed, from v = 0 to at
least :data:`LABEL_REACH` on each side asked for), so the labels at a
speed do not depend on the grid requested; the requested speeds only pick
rows of that scan.

Critical speeds are found on the internal scan first (strict sign changes:
opposite signs with only zeros between, within one side of v = 0), then
refined by ``scipy.optimize.brentq`` on the quantity that crosses zero, so
a speed is reported only where a sign change was seen (``None`` otherwise,
never a guessed bracket); a real part that is 0 at the start or end of the
scan is no crossing. Two crossings closer than 1 cm/s can be missed.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from .._native import eigen as _eigen
from ..errors import ParameterError
from .stability_limits import MAX_SPEED, MAX_SPEEDS, SCAN_STEP

__all__ = [
    "Crossing", "StabilityResult", "analyse", "eigenvalues", "label_modes",
    "state_matrix", "DEFAULT_SPEEDS", "MAX_SPEED", "MAX_SPEEDS", "SCAN_STEP",
]

MODES = ("weave", "capsize", "caster", "other")
#: Default scan grid [m/s]: Meijaard et al. (2007) figure 3 range, 1 cm/s step.
DEFAULT_SPEEDS = np.linspace(0.0, 10.0, 1001)
DEFAULT_SPEEDS.setflags(write=False)
_EPS = np.finfo(float).eps


def eigenvalues(M, C1, K0, K2, g, speeds, vectors=False):
    """Eigenvalues (and eigenvectors) of the linearised bicycle at each speed,
    computed natively.

    Parameters
    ----------
    M : (2, 2) array_like
        Mass matrix [kg m^2] of ``M q'' + v C1 q' + (g K0 + v^2 K2) q = f``
        (Meijaard et al. 2007), ``q = [phi, delta]``; symmetric positive
        definite.
    C1 : (2, 2) array_like
        Velocity-damping matrix [kg m] (times the speed v).
    K0 : (2, 2) array_like
        Gravity stiffness matrix [kg m] (times g).
    K2 : (2, 2) array_like
        Speed stiffness matrix [kg] (times v^2).
    g : float
        Gravitational acceleration [m/s^2].
    speeds : float or (n,) array_like
        Forward speeds [m/s].
    vectors : bool, optional
        Also return the eigenvectors (default False).

    Returns
    -------
    eigenvalues : numpy.ndarray
        Complex, ``(n, 4)`` [1/s], sorted per speed by real part descending
        then imaginary part descending; ``(4,)`` for a scalar ``speeds``.
    eigenvectors : numpy.ndarray
        Only with ``vectors=True``: complex ``(n, 4, 4)`` (``(4, 4)`` for a
        scalar ``speeds``) whose column ``j`` belongs to eigenvalue ``j``:
        state order ``[phi, delta, phidot, deltadot]``, unit Euclidean norm,
        largest-modulus component real and positive.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the argument: wrong shapes, NaN/inf, or an ``M`` that is not
        symmetric positive definite.
    """
    return _eigen.eigenvalues(M, C1, K0, K2, g, speeds, vectors)


def state_matrix(M, C1, K0, K2, g, speed):
    """First-order system matrix ``A`` with ``x' = A x``,
    ``x = [phi, delta, phidot, deltadot]``.

    Parameters
    ----------
    M : (2, 2) array_like
        Mass matrix [kg m^2] of ``M q'' + v C1 q' + (g K0 + v^2 K2) q = f``
        (Meijaard et al. 2007), ``q = [phi, delta]``; symmetric positive
        definite.
    C1 : (2, 2) array_like
        Velocity-damping matrix [kg m] (times the speed v).
    K0 : (2, 2) array_like
        Gravity stiffness matrix [kg m] (times g).
    K2 : (2, 2) array_like
        Speed stiffness matrix [kg] (times v^2).
    g : float
        Gravitational acceleration [m/s^2].
    speed : float or (n,) array_like
        Forward speed(s) [m/s].

    Returns
    -------
    numpy.ndarray
        ``A = [[0, I], [-M^-1 (g K0 + v^2 K2), -M^-1 v C1]]`` (the lower
        blocks in 1/s^2 and 1/s), ``(4, 4)`` for a scalar ``speed``,
        ``(n, 4, 4)`` for a 1-D array.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the argument: wrong shapes, NaN/inf, or an ``M`` that is not
        symmetric positive definite.
    """
    M, C1, K0, K2, g = _eigen.check_model(M, C1, K0, K2, g)
    v, scalar = _eigen.check_speeds(speed, "speed")
    K = g * K0[None] + (v ** 2)[:, None, None] * K2[None]
    C = v[:, None, None] * C1[None]
    A = np.zeros((v.size, 4, 4))
    A[:, 0, 2] = A[:, 1, 3] = 1.0
    A[:, 2:, :2] = -np.linalg.solve(M, K)
    A[:, 2:, 2:] = -np.linalg.solve(M, C)
    return A[0] if scalar else A


# ---------------------------------------------------------------------------
# Mode labels
# ---------------------------------------------------------------------------

def _label_one(row, hint):
    """Labels for the four sorted roots at one speed, and the weave indices.

    ``hint`` is the weave real part at a neighbouring speed (or None).
    """
    labels = ["other"] * 4
    pos = [j for j in range(4) if row[j].imag > 0.0]
    if len(pos) == 0:
        if hint is None:
            k = 0
        else:
            k = min(range(3), key=lambda k: abs(0.5 * (row[k].real + row[k + 1].real) - hint))
        weave = (k, k + 1)
    else:
        if len(pos) == 1 or hint is None:
            j = pos[0]
        else:
            j = min(pos, key=lambda j: abs(row[j].real - hint))
        weave = (j, _conjugate_index(row, j))
    labels[weave[0]] = labels[weave[1]] = "weave"
    rest = [j for j in range(4) if j not in weave]
    if all(row[j].imag == 0.0 for j in rest):
        labels[rest[0]], labels[rest[1]] = "capsize", "caster"
    return labels, weave


def _conjugate_index(row, j):
    """Index of the conjugate of row[j] (exact: the solver makes pairs
    exactly conjugate); normally j + 1 in the sort order."""
    target = np.conj(row[j])
    return next(k for k in range(4) if k != j and row[k] == target)


def _label_path(ev, speeds=None):
    """Labels (n, 4) and weave indices (n, 2) along a path of speeds.

    Negative and non-negative speeds are labelled separately: reversing
    the speed negates every eigenvalue (s(-v) = -s(v)), so the roots that
    form the weave pair at -v are not the continuation of those at +v and
    continuity through v = 0 would mislabel them.
    """
    n = ev.shape[0]
    labels = np.empty((n, 4), dtype="<U7")
    weave = np.zeros((n, 2), dtype=int)
    if speeds is None:
        segments = [np.arange(n)]
    else:
        neg = np.asarray(speeds) < 0.0
        segments = [np.flatnonzero(neg), np.flatnonzero(~neg)]
    for seg in segments:
        if seg.size:
            _label_segment(ev, seg, labels, weave)
    return labels, weave


def _label_segment(ev, seg, labels, weave):
    rows = ev[seg]
    one = (rows.imag > 0.0).sum(axis=1) == 1
    # Rows with exactly one complex pair need no hint (the pair is the
    # weave, the larger real root capsize): labelled at once, as
    # _label_one would. Only the others are followed one by one.
    if one.any():
        r = rows[one]
        n1, cols = r.shape[0], np.arange(4)[None, :]
        j = np.argmax(r.imag > 0.0, axis=1)   # +imag root of the pair
        k = np.argmax(r.imag < 0.0, axis=1)   # its (exact) conjugate
        real = (cols != j[:, None]) & (cols != k[:, None])
        first, second = np.argmax(real, axis=1), 3 - np.argmax(real[:, ::-1], axis=1)
        lab = np.empty((n1, 4), dtype="<U7")
        at = np.arange(n1)
        lab[at, j] = lab[at, k] = "weave"
        lab[at, first], lab[at, second] = "capsize", "caster"
        labels[seg[one]] = lab
        weave[seg[one]] = np.stack([j, k], axis=1)
    ones = np.flatnonzero(one)
    start = int(ones[0]) if ones.size else 0

    def hint(p):
        i = seg[p]
        return 0.5 * (ev[i, weave[i, 0]].real + ev[i, weave[i, 1]].real)

    # from the first speed whose weave is unambiguous, outwards both ways,
    # each ambiguous speed hinted by its already labelled neighbour
    ambiguous = np.flatnonzero(~one)
    for p in ambiguous[ambiguous >= start]:
        labels[seg[p]], weave[seg[p]] = _label_one(ev[seg[p]], hint(p - 1) if p > start else None)
    for p in ambiguous[ambiguous < start][::-1]:
        labels[seg[p]], weave[seg[p]] = _label_one(ev[seg[p]], hint(p + 1))


def label_modes(eigenvalues, speeds=None):
    """Mode label per root: 'weave', 'capsize', 'caster' or 'other'.

    The rule is in the module docstring.

    Parameters
    ----------
    eigenvalues : (n, 4) array_like
        Complex eigenvalues [1/s] as returned by :func:`eigenvalues`, rows
        ordered along increasing (or decreasing) speed.
    speeds : (n,) array_like, optional
        The speeds of the rows [m/s]; pass them when the path may include
        negative speeds (they are labelled apart from the non-negative
        ones). Default: all rows labelled as one path.

    Returns
    -------
    numpy.ndarray
        String array of the shape of ``eigenvalues``.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``eigenvalues`` (not of shape ``(n, 4)``) or ``speeds`` (not
        finite, not 1-D, or not one per row).
    """
    ev = np.asarray(eigenvalues)
    if ev.ndim != 2 or ev.shape[1] != 4:
        raise ParameterError("eigenvalues", f"must have shape (n, 4), got {ev.shape}")
    if speeds is not None:
        speeds, _ = _eigen.check_speeds(speeds)
        if speeds.size != ev.shape[0]:
            raise ParameterError("speeds", f"has {speeds.size} entries for {ev.shape[0]} rows")
    return _label_path(ev, speeds)[0]


# ---------------------------------------------------------------------------
# Result
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Crossing:
    """A mode's real part crossing zero at ``speed``.

    ``direction`` is 'stabilising' (to negative with increasing speed) or
    'destabilising'. ``mode`` is 'weave', 'capsize', 'caster' or 'other'.
    ``real_root``: a single real root crosses (else a complex pair does).
    """

    mode: str
    speed: float
    direction: str
    #: a real root through 0 (det(g K0 + v^2 K2) = 0), not a complex pair
    real_root: bool = False


@dataclass(eq=False)  # fields are arrays: no element-wise __eq__
class StabilityResult:
    """Eigenvalues over a speed grid with labelled modes and critical speeds.

    Attributes
    ----------
    speeds : (n,) ndarray of float
        The requested speeds [m/s] (what is listed).
    eigenvalues : (n, 4) ndarray of complex
        [1/s], sorted per speed (real part descending, then imaginary part
        descending).
    modes : (n, 4) ndarray of str
        The label of each eigenvalue (see module docstring).
    weave_speed : float or None
        First speed >= 0 where the weave becomes stable (its largest real
        part crosses zero downwards), or None in this range.
    capsize_speed : float or None
        First speed >= 0 where the capsize root crosses zero upwards
        (becomes unstable), or None in this range.
    stable_ranges : list of (lo, hi)
        Where all real parts < 0. An end that equals an end of
        ``scan_range`` is the end of the scan, not a crossing: the range may
        continue beyond it.
    mode_stable_ranges : dict
        ``{'weave', 'capsize', 'caster': [(lo, hi), ...]}``, where that
        mode's (largest) real part is < 0, ends as for ``stable_ranges``.
        Keeps visible what has no crossing: with a 0.3 m front crown the
        weave is stable at every scanned speed above 0 but has no weave
        speed (its real part is 0 at v = 0, the scan's start).
    double_root_speed : float or None
        First speed where the weave pair is born (two real roots merge into
        a complex pair with increasing speed), or None.
    double_root_value : float or None
        The double root there [1/s], or None.
    crossings : list
        Every zero crossing of the weave (largest real part), capsize and
        caster real parts, in order of speed; the direction is with respect
        to increasing speed (negative speeds included).
    scan_range : (lo, hi)
        [m/s], where critical speeds were searched.
    scan_step : float
        The internal scan's largest step [m/s].
    """

    speeds: np.ndarray
    eigenvalues: np.ndarray
    modes: np.ndarray
    weave_speed: float | None
    capsize_speed: float | None
    stable_ranges: list = field(default_factory=list)
    double_root_speed: float | None = None
    double_root_value: float | None = None
    crossings: list = field(default_factory=list)
    mode_stable_ranges: dict = field(default_factory=dict)
    scan_range: tuple | None = None
    scan_step: float | None = None

    @property
    def speed_range(self):
        """The scanned range (lo, hi) [m/s]."""
        if self.scan_range is not None:
            return float(self.scan_range[0]), float(self.scan_range[1])
        return float(self.speeds[0]), float(self.speeds[-1])

    def mode_values(self, mode):
        """The eigenvalues of one mode at every listed speed.

        Parameters
        ----------
        mode : str
            'weave', 'capsize', 'caster' or 'other'.

        Returns
        -------
        numpy.ndarray
            Complex ``(n, k)`` [1/s], one row per speed of ``speeds``, NaN
            where the mode is absent; k = 2 for 'weave' (weave_1, weave_2)
            and 'other', else 1.
        """
        k = 2 if mode in ("weave", "other") else 1
        out = np.full((len(self.speeds), k), np.nan + 0j)
        for i in range(len(self.speeds)):
            vals = self.eigenvalues[i][self.modes[i] == mode]
            out[i, :vals.size] = vals[:k]
        return out

    def to_dataframe(self):
        """One row per speed: ``speed``, ``<mode>_real``/``<mode>_imag`` for
        weave_1, weave_2, capsize, caster (and other_1, other_2 when some
        speed has them), and ``stable``. Units: m/s and 1/s."""
        import pandas as pd

        cols = {"speed": np.asarray(self.speeds, dtype=float)}
        names = {"weave": ["weave_1", "weave_2"], "capsize": ["capsize"],
                 "caster": ["caster"], "other": ["other_1", "other_2"]}
        for mode in MODES:
            if mode == "other" and not (self.modes == "other").any():
                continue
            vals = self.mode_values(mode)
            for j, name in enumerate(names[mode]):
                cols[f"{name}_real"] = vals[:, j].real
                cols[f"{name}_imag"] = vals[:, j].imag
        cols["stable"] = (self.eigenvalues.real < 0.0).all(axis=1)
        return pd.DataFrame(cols)

    def to_dict(self):
        """JSON-ready: floats, strings, lists and None only."""
        def num(x):  # RFC 8259 has no NaN or inf: null where no value exists
            return None if x is None or not np.isfinite(x) else float(x)

        return {
            "speed_range": list(self.speed_range),
            "scan_step": num(self.scan_step),
            "weave_speed": num(self.weave_speed),
            "capsize_speed": num(self.capsize_speed),
            "stable_ranges": [[float(lo), float(hi)] for lo, hi in self.stable_ranges],
            "mode_stable_ranges": {m: [[float(lo), float(hi)] for lo, hi in r]
                                   for m, r in self.mode_stable_ranges.items()},
            "double_root_speed": num(self.double_root_speed),
            "double_root_value": num(self.double_root_value),
            "crossings": [{"mode": c.mode, "speed": float(c.speed), "direction": c.direction,
                           "real_root": c.real_root}
                          for c in self.crossings],
            "speeds": [float(v) for v in self.speeds],
            "eigenvalues": [[[num(z.real), num(z.imag)] for z in row]
                            for row in self.eigenvalues],
            "modes": [[str(m) for m in row] for row in self.modes],
        }


# ---------------------------------------------------------------------------
# Analysis
# ---------------------------------------------------------------------------

class _Undefined(Exception):
    """The refined quantity does not exist at a trial speed."""


def _weave_real(row, labels):
    return max(z.real for z, m in zip(row, labels) if m == "weave")


def _single_real(mode):
    def value(row, labels):
        vals = [z for z, m in zip(row, labels) if m == mode]
        if len(vals) != 1 or vals[0].imag != 0.0:
            return np.nan
        return vals[0].real
    return value


def _weave_discriminant(row, labels, weave):
    """Signed discriminant of the weave pair: ((r1 - r2)/2)^2 if real,
    -imag^2 if complex. Smooth through the double root."""
    a, b = row[weave[0]], row[weave[1]]
    if a.imag != 0.0:
        return -(a.imag ** 2)
    return (0.5 * (a.real - b.real)) ** 2


class _Analyser:
    """Evaluates mode quantities at single speeds for root refinement."""

    def __init__(self, M, C1, K0, K2, g):
        self.model = (M, C1, K0, K2, g)

    def roots(self, v):
        return _eigen.eigen_checked(*self.model, np.array([float(v)]))[0][0]

    def quantity(self, kind, hint):
        """f(v) for brentq; ``hint`` is the weave real part at the bracket's
        left end (keeps the labels those of the grid)."""
        def f(v):
            row = self.roots(v)
            if kind == "max_real":
                return float(row.real.max())
            labels, weave = _label_one(row, hint)
            if kind == "weave":
                val = _weave_real(row, labels)
            elif kind == "birth":
                val = _weave_discriminant(row, labels, weave)
            else:
                val = _single_real(kind)(row, labels)
            if not np.isfinite(val):
                raise _Undefined(kind)
            return float(val)
        return f


def _zero_in(f, a, b, fa, fb):
    """The zero of f between grid speeds a < b (fa, fb of opposite sign), or
    None if the sign change cannot be confirmed."""
    def sign_change(x0, x1, f0, f1):
        if f0 == 0.0:
            return x0
        if f1 == 0.0:
            return x1
        x = brentq(f, x0, x1, xtol=1e-15, rtol=4 * _EPS, maxiter=200)
        # brentq also "converges" onto a jump: where two modes collide and
        # swap labels the labelled real part is discontinuous. Only a
        # genuine zero (the quantity small there) is a crossing.
        if abs(f(x)) > 1e-9 * max(abs(f0), abs(f1)) + 1e-12:
            raise ValueError("a jump, not a zero")
        return x

    try:
        return sign_change(a, b, fa, fb)
    except (_Undefined, ValueError):
        pass
    # the quantity is undefined somewhere inside: look on a finer grid
    xs = np.linspace(a, b, 65)
    vals = []
    for x in xs:
        try:
            vals.append(f(x))
        except _Undefined:
            vals.append(np.nan)
    for i in range(len(xs) - 1):
        f0, f1 = vals[i], vals[i + 1]
        if np.isfinite(f0) and np.isfinite(f1) and (f0 < 0.0) != (f1 < 0.0):
            try:
                return sign_change(xs[i], xs[i + 1], f0, f1)
            except (_Undefined, ValueError):
                return None
    return None


def _signs(values, scale):
    """-1, 0 or +1 per grid speed; |value| <= 64 eps * scale counts as 0
    (e.g. the undamped weave pair on the imaginary axis at v = 0), NaN too
    (the quantity does not exist there)."""
    v = np.asarray(values, dtype=float)
    out = np.sign(v)
    out[~np.isfinite(v) | (np.abs(v) <= 64 * _EPS * scale)] = 0.0
    return out


def _grid_crossings(values, scale, speeds):
    """Brackets (i, j), i < j, of strict sign changes: values[i] and
    values[j] of opposite signs with only zeros between them. A zero at
    the start or end of the scan is no crossing; nor is a touch of zero
    with the same sign on both sides; nor a change between a negative and
    a non-negative speed (labelled apart, see ``_label_path``: v = 0
    starts the forward scan)."""
    sg = _signs(values, scale)
    nz = np.flatnonzero(sg != 0.0)
    # NaN is treated as a zero: brackets never span a speed where the
    # quantity does not exist except through the finer look in _zero_in
    out = []
    for a, b in zip(nz[:-1], nz[1:]):
        if (sg[a] != sg[b] and np.isfinite(values[a + 1:b]).all()
                and (speeds[a] < 0.0) == (speeds[b] < 0.0)):
            out.append((int(a), int(b)))
    return out


#: The internal labelling scan reaches at least this far from 0 on each
#: side that is asked for, so the weave is followed from its birth whatever
#: range the caller asks for [m/s].
LABEL_REACH = 10.0


def _check_grid(speeds, name="speeds"):
    v, _ = _eigen.check_speeds(speeds, name)
    if v.size < 1:
        raise ParameterError(name, "needs at least one speed")
    if v.size > MAX_SPEEDS:
        raise ParameterError(name, f"has {v.size} speeds; at most {MAX_SPEEDS} "
                             "(stability.MAX_SPEEDS)")
    if not (np.diff(v) > 0.0).all():
        raise ParameterError(name, "must be strictly increasing")
    if np.abs(v).max() > MAX_SPEED:
        raise ParameterError(name, f"must lie within +/-{MAX_SPEED:g} m/s "
                             f"(stability.MAX_SPEED), got {np.abs(v).max():g}")
    return v


def _check_range(scan_range, v):
    if scan_range is None:
        return float(v[0]), float(v[-1])
    r, _ = _eigen.check_speeds(scan_range, "scan_range")
    if r.size != 2 or not r[0] <= r[1]:
        raise ParameterError("scan_range", f"must be (lo, hi) with lo <= hi, got {scan_range!r}")
    lo, hi = float(r[0]), float(r[1])
    if max(abs(lo), abs(hi)) > MAX_SPEED:
        raise ParameterError("scan_range", f"must lie within +/-{MAX_SPEED:g} m/s")
    if lo > v[0] or hi < v[-1]:
        raise ParameterError("scan_range", f"({lo:g}, {hi:g}) must contain every speed "
                             f"({v[0]:g} to {v[-1]:g})")
    return lo, hi


def _steps(a, b):
    """a, b and points between at most SCAN_STEP apart (just a if b <= a)."""
    if not b > a:
        return np.array([float(a)])
    n = max(int(np.ceil((b - a) / SCAN_STEP - 1e-9)), 1)
    return np.linspace(a, b, n + 1)


def _label_grid(v, lo, hi):
    """The internal scan: every requested speed, the scan range in steps of
    at most SCAN_STEP, and on each side of 0 that is asked for, 0 to at
    least LABEL_REACH (so labels are followed from the same place whatever
    the request)."""
    parts = [v, np.array([lo, hi])]
    if hi >= 0.0:
        parts.append(_steps(max(lo, 0.0) if lo > 0.0 else 0.0, max(hi, LABEL_REACH)))
        parts.append(_steps(0.0, max(lo, 0.0)))
    if lo < 0.0:
        parts.append(_steps(min(lo, -LABEL_REACH), min(hi, 0.0) if hi < 0.0 else 0.0))
        parts.append(_steps(min(hi, 0.0), 0.0) if hi < 0.0 else np.zeros(0))
    return np.unique(np.concatenate(parts))


def analyse(M, C1, K0, K2, g, speeds=None, *, scan_range=None):
    """Eigenvalues, mode labels and critical speeds, independent of the grid.

    Parameters
    ----------
    M, C1, K0, K2 : (2, 2) array_like
        The linearised model ``M q'' + v C1 q' + (g K0 + v^2 K2) q = f``.
    g : float
        Gravitational acceleration [m/s^2].
    speeds : array_like, strictly increasing, optional
        Speeds [m/s] at which eigenvalues and labels are reported (one or
        more, at most :data:`MAX_SPEEDS`, within +/- :data:`MAX_SPEED`);
        default :data:`DEFAULT_SPEEDS` (0 to 10 m/s in 1 cm/s steps).
    scan_range : (lo, hi), optional
        Where critical speeds and stable ranges are searched; must contain
        ``speeds``; default their first and last.

    Returns
    -------
    StabilityResult

    Notes
    -----
    Labels and critical speeds come from an internal scan in steps of at
    most :data:`SCAN_STEP` (and through every requested speed), labelled by
    continuation from the same place whatever is asked for, so a coarse
    and a fine request give the same labels and speeds. A crossing needs a
    strict sign change inside the scan range; the start of the range (or
    a real part that is 0 there) is none.
    """
    model = _eigen.check_model(M, C1, K0, K2, g)
    v = _check_grid(DEFAULT_SPEEDS if speeds is None else speeds)
    lo, hi = _check_range(scan_range, v)
    grid = _label_grid(v, lo, hi)
    ev, _ = _eigen.eigen_checked(*model, grid)
    if not np.isfinite(ev).all():
        bad = float(grid[np.flatnonzero(~np.isfinite(ev).all(axis=1))[0]])
        raise ParameterError("M", f"the eigenvalues are not finite at {bad:g} m/s: the "
                             "matrices are too badly scaled for double precision")
    labels, weave = _label_path(ev, grid)
    listed = np.searchsorted(grid, v)
    inside = np.flatnonzero((grid >= lo) & (grid <= hi))
    crit = _critical(model, grid[inside], ev[inside], labels[inside], weave[inside])
    return StabilityResult(
        speeds=v, eigenvalues=ev[listed], modes=labels[listed],
        scan_range=(lo, hi), scan_step=SCAN_STEP, **crit)


def _critical(model, v, ev, labels, weave):
    """Crossings, critical speeds and stable ranges on the scan ``v``
    (labels and weave indices from the internal scan)."""
    n = v.size
    an = _Analyser(*model)
    idx = np.arange(n)
    hints = 0.5 * (ev[idx, weave[:, 0]].real + ev[idx, weave[:, 1]].real)
    scale = np.abs(ev).max(axis=1) if n else np.zeros(0)
    scale = float(scale.max()) if n else 1.0

    def refine(kind, values):
        """[(i, j, speed, direction)] per confirmed zero of ``kind`` between
        scan speeds v[i] < v[j] of opposite sign."""
        out = []
        for i, j in _grid_crossings(values, scale, v):
            f = an.quantity(kind, hints[i])
            x = _zero_in(f, v[i], v[j], values[i], values[j])
            if x is not None:
                out.append((i, j, x, "stabilising" if values[j] < 0.0 else "destabilising"))
        return out

    # the per-row quantities of _weave_real, _single_real, _weave_discriminant, at once
    is_weave = labels == "weave"
    mode_vals = {"weave": np.where(is_weave, ev.real, -np.inf).max(axis=1)}
    for mode in ("capsize", "caster"):
        mine = labels == mode
        ok = (mine.sum(axis=1) == 1) & (np.where(mine, ev.imag, 0.0) == 0.0).all(axis=1)
        mode_vals[mode] = np.where(ok, np.where(mine, ev.real, 0.0).sum(axis=1), np.nan)
    found = {mode: refine(mode, vals) for mode, vals in mode_vals.items()}
    crossings = sorted([Crossing(mode, x, d) for mode, hits in found.items()
                        for _, _, x, d in hits] + _real_root_crossings(model, an, v, hints),
                       key=lambda c: c.speed)
    crossings = _unique(crossings)

    # the classic characteristic speeds are for forward riding (v >= 0);
    # crossings at negative speed stay listed in ``crossings``
    forward = [c for c in crossings if c.speed >= 0.0]
    # Meijaard et al. (2007): where the weave motion turns stable -- also
    # through a real root of the weave pair before it turns oscillatory
    weave_speed = next((c.speed for c in forward
                        if c.mode == "weave" and c.direction == "stabilising"), None)
    capsize_speed = next((c.speed for c in forward
                          if c.mode == "capsize" and c.direction == "destabilising"), None)

    # self-stable ranges: where the largest real part (of any root) < 0;
    # label-free and continuous in speed, so its zeros are always bracketed
    max_real = ev.real.max(axis=1)
    stable_ranges = _ranges(v, _signs(max_real, scale), refine("max_real", max_real))
    mode_stable_ranges = {
        mode: _ranges(v, _signs(vals, scale), found[mode])
        for mode, vals in mode_vals.items()}

    # weave birth: the weave pair's discriminant goes from >= 0 to < 0
    a, b = ev[idx, weave[:, 0]], ev[idx, weave[:, 1]]
    disc = np.where(a.imag != 0.0, -(a.imag ** 2), (0.5 * (a.real - b.real)) ** 2)
    births = [(i, x) for i, _, x, d in refine("birth", disc) if d == "stabilising"]
    double_root_speed = double_root_value = None
    if births:
        i, double_root_speed = births[0]
        row = an.roots(double_root_speed)
        _, w = _label_one(row, hints[i])
        double_root_value = float(0.5 * (row[w[0]].real + row[w[1]].real))
    return dict(weave_speed=weave_speed, capsize_speed=capsize_speed,
                stable_ranges=stable_ranges, mode_stable_ranges=mode_stable_ranges,
                double_root_speed=double_root_speed, double_root_value=double_root_value,
                crossings=crossings)


def _real_root_crossings(model, an, v, hints):
    """Label-free: a real root passes through 0 exactly where the constant
    coefficient det(g K0 + v^2 K2) of the characteristic polynomial changes
    sign. This finds the crossings the labelled quantities cannot confirm:
    where, within one scan step, a pair splits, one root crosses 0 and meets
    another root (the labelled real parts jump there)."""
    M, C1, K0, K2, g = model

    def det(x):
        K = g * K0 + x * x * K2
        return float(K[0, 0] * K[1, 1] - K[0, 1] * K[1, 0])

    vals = np.array([det(x) for x in v])
    scale = float(np.abs(vals).max()) if v.size else 1.0
    out = []
    for i, j in _grid_crossings(vals, scale, v):
        x = brentq(det, v[i], v[j], xtol=1e-15, rtol=4 * _EPS, maxiter=200)
        row = an.roots(x)
        labels, _ = _label_one(row, hints[i])
        mode = labels[int(np.argmin(np.abs(row.real)))]
        d = 1e-7 * max(1.0, abs(x))
        before = int((an.roots(x - d).real > 0.0).sum())
        after = int((an.roots(x + d).real > 0.0).sum())
        out.append(Crossing(mode, x, "stabilising" if after < before else "destabilising",
                            real_root=True))
    return out


def _unique(crossings):
    """One entry per crossing: a real-root crossing also found through the
    labelled quantities (at the same speed) is kept once, as found there."""
    out = []
    for c in crossings:
        twin = next((o for o in out if abs(o.speed - c.speed) <= 1e-9 * max(1.0, abs(c.speed))),
                    None)
        if twin is None:
            out.append(c)
        elif twin.real_root and not c.real_root:
            out[out.index(twin)] = Crossing(c.mode, c.speed, c.direction, real_root=True)
        elif c.real_root and not twin.real_root:
            out[out.index(twin)] = Crossing(twin.mode, twin.speed, twin.direction,
                                            real_root=True)
    return out


def _ranges(v, signs, hits):
    """Maximal runs of scan speeds where a quantity is negative (``signs``
    from :func:`_signs`), as (lo, hi). An end next to a confirmed crossing
    (``hits``: (i, j, speed, direction)) is that crossing; an end at the
    end of the scan, or with only zeros between it and the end of the scan
    (e.g. the undamped weave at v = 0), is that end of the scan; otherwise
    it is the last negative scan speed."""
    starts = {j: x for _, j, x, _ in hits}  # a run beginning at j follows x
    ends = {i: x for i, _, x, _ in hits}    # a run ending at i precedes x
    out = []
    k, n = 0, v.size
    while k < n:
        if signs[k] >= 0.0:
            k += 1
            continue
        j = k
        while j + 1 < n and signs[j + 1] < 0.0:
            j += 1
        if k in starts:
            lo = float(starts[k])
        else:
            lo = float(v[0]) if not signs[:k].any() else float(v[k])
        if j in ends:
            hi = float(ends[j])
        else:
            hi = float(v[-1]) if not signs[j + 1:].any() else float(v[j])
        out.append((lo, hi))
        k = j + 1
    return out
