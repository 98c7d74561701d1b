"""Smooth stability measures of M q'' + v C1 q' + (g K0 + v^2 K2) q = 0: Routh-Hurwitz.

The characteristic polynomial det(M s^2 + v C1 s + g K0 + v^2 K2) =
a4 s^4 + a3 s^3 + a2 s^2 + a1 s + a0 of the 2-by-2 model has, with w = v^2,

    a4 = det M,  a3 = v c3,  a2 = c20 + c21 w,  a1 = v (c10 + c11 w),
    a0 = det(g K0 + w K2) = k0 + k1 w + k2 w^2,

and the third Hurwitz determinant
Delta3 = a3 a2 a1 - a4 a1^2 - a3^2 a0 = v^2 (d0 + d1 w + d2 w^2).
With a4 > 0 (M positive definite) every root has a negative real part iff
a0, a1, a2, a3 and Delta3 are all positive (Lienard-Chipart). By Orlando's
formula Delta3 = a4^3 prod_{i<j} (s_i + s_j): it changes sign where the
complex weave pair crosses the imaginary axis, and a0 = a4 prod s_i where a
real root crosses zero. So, in the definitions of Meijaard et al. (2007)
used by ``bikemodels stability``:

* weave speed^2 = the root of d0 + d1 w + d2 w^2 where it goes from negative
  to positive with increasing w: w = 2 d0 / (-d1 - sqrt(d1^2 - 4 d2 d0));
* capsize speed^2 = the root of a0(w) where it goes from positive to
  negative: w = 2 k0 / (-k1 + sqrt(k1^2 - 4 k2 k0)).

These closed forms are smooth in the parameters wherever the crossing is
simple; that is what the optimiser uses. Every function here is plain
arithmetic on the entries, so it works unchanged on numpy arrays (any
leading batch shape, ``(..., 2, 2)`` matrices) and on casadi SX/MX (2 x 2
matrices). The numpy route (:func:`critical_speeds`, :func:`stable_ranges`,
vectorised over batches) also checks what crosses, algebraically: where
Delta3 = 0 the polynomial has the factor s^2 + a1/a3, a weave pair on the
axis iff a1/a3 > 0; where a0 = 0 the other three roots hold the complex
weave iff the discriminant of p(s)/s is negative. Tests hold it equal to
the eigenvalue route.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Polynomials", "polynomials", "coefficients", "hurwitz_conditions", "shifted",
           "weave_speed_squared", "capsize_speed_squared", "weave_frequency_squared",
           "capsize_cubic_discriminant", "critical_speeds", "stable_ranges", "stable_ranges_batch"]


def _e(X, i, j):
    """Entry (i, j) of a numpy (..., 2, 2) array or a casadi 2 x 2 matrix."""
    return X[..., i, j] if isinstance(X, np.ndarray) else X[i, j]


def _det(X):
    return _e(X, 0, 0) * _e(X, 1, 1) - _e(X, 0, 1) * _e(X, 1, 0)


def _mixed(X, Y):
    """det(X + Y) - det X - det Y: the bilinear cross term of a 2 x 2 determinant."""
    return (_e(X, 0, 0) * _e(Y, 1, 1) + _e(Y, 0, 0) * _e(X, 1, 1)
            - _e(X, 0, 1) * _e(Y, 1, 0) - _e(Y, 0, 1) * _e(X, 1, 0))


@dataclass(frozen=True)
class Polynomials:
    """The characteristic coefficients as polynomials in w = v^2 (see module docstring)."""

    a4: object
    c3: object
    c20: object
    c21: object
    c10: object
    c11: object
    k0: object
    k1: object
    k2: object
    d0: object
    d1: object
    d2: object


def polynomials(M, C1, K0, K2, g) -> Polynomials:
    """Coefficients of a_i(v) and Delta3(v) / v^2 in powers of w = v^2 (see the
    module docstring).

    Parameters
    ----------
    M : array_like or casadi matrix
        Mass matrix of Meijaard et al. (2007) [kg m^2], 2 x 2 or with leading
        batch dimensions ``(..., 2, 2)``, as are the three below.
    C1 : array_like or casadi matrix
        Velocity-sensitivity matrix (multiplied by v) [kg m].
    K0 : array_like or casadi matrix
        Gravity-dependent stiffness matrix (multiplied by g) [kg m].
    K2 : array_like or casadi matrix
        Velocity-dependent stiffness matrix (multiplied by v^2) [kg].
    g : float
        Gravitational acceleration [m/s^2].

    Returns
    -------
    Polynomials
        Plain arithmetic of the entries: floats, arrays of the batch shape, or
        casadi expressions.
    """
    if isinstance(M, np.ndarray) or not hasattr(M, "shape"):
        M, C1, K0, K2 = (np.asarray(X, dtype=float) for X in (M, C1, K0, K2))
    a4 = _det(M)
    c3 = _mixed(M, C1)
    c20, c21 = g * _mixed(M, K0), _mixed(M, K2) + _det(C1)
    c10, c11 = g * _mixed(C1, K0), _mixed(C1, K2)
    k0, k1, k2 = g * g * _det(K0), g * _mixed(K0, K2), _det(K2)
    d0 = c3 * c20 * c10 - a4 * c10 * c10 - c3 * c3 * k0
    d1 = c3 * (c20 * c11 + c21 * c10) - 2 * a4 * c10 * c11 - c3 * c3 * k1
    d2 = c3 * c21 * c11 - a4 * c11 * c11 - c3 * c3 * k2
    return Polynomials(a4, c3, c20, c21, c10, c11, k0, k1, k2, d0, d1, d2)


def coefficients(P: Polynomials, v):
    """The characteristic polynomial's coefficients at one speed.

    Parameters
    ----------
    P : Polynomials
        From :func:`polynomials`.
    v : float or array_like or casadi expression
        Forward speed [m/s].

    Returns
    -------
    list
        [a0, a1, a2, a3, a4] of a4 s^4 + ... + a0 (s in 1/s).
    """
    w = v * v
    return [P.k0 + w * (P.k1 + w * P.k2), v * (P.c10 + w * P.c11), P.c20 + w * P.c21,
            v * P.c3, P.a4 + 0 * v]


def hurwitz_conditions(a):
    """The Lienard-Chipart conditions of a quartic with a4 > 0.

    Parameters
    ----------
    a : sequence
        Coefficients [a0, a1, a2, a3, a4].

    Returns
    -------
    list
        [a0, a1, a2, a3, Delta3]: all positive iff every root has a negative
        real part (asymptotically stable).
    """
    a0, a1, a2, a3, a4 = a
    return [a0, a1, a2, a3, a3 * a2 * a1 - a4 * a1 * a1 - a3 * a3 * a0]


def shifted(a, sigma):
    """Coefficients of p(z - sigma).

    Its roots are those of p plus sigma, so p(z - sigma) is Hurwitz iff every
    root of p has real part < -sigma (a stability margin).

    Parameters
    ----------
    a : sequence
        Coefficients [a0, a1, a2, a3, a4] of p.
    sigma : float or casadi expression
        The shift [1/s].

    Returns
    -------
    list
        The five shifted coefficients, lowest power first.
    """
    a0, a1, a2, a3, a4 = a
    s = sigma
    return [a0 - a1 * s + a2 * s * s - a3 * s ** 3 + a4 * s ** 4,
            a1 - 2 * a2 * s + 3 * a3 * s * s - 4 * a4 * s ** 3,
            a2 - 3 * a3 * s + 6 * a4 * s * s,
            a3 - 4 * a4 * s,
            a4]


def _sqrt(x):
    return np.sqrt(x) if isinstance(x, (np.ndarray, float, np.floating)) else x ** 0.5


def weave_speed_squared(P: Polynomials):
    """The weave speed squared: the w = v^2 where Delta3 / v^2 goes from negative
    to positive (the weave pair becomes stable; Meijaard et al. 2007).

    Parameters
    ----------
    P : Polynomials
        From :func:`polynomials`.

    Returns
    -------
    float or numpy.ndarray or casadi expression
        w [m^2/s^2]; NaN (numpy) where there is no such real root.
    """
    disc = P.d1 * P.d1 - 4 * P.d2 * P.d0
    return 2 * P.d0 / (-P.d1 - _sqrt(disc))


def capsize_speed_squared(P: Polynomials):
    """The capsize speed squared: the w = v^2 where a0 goes from positive to
    negative (a real root turns unstable; Meijaard et al. 2007).

    Parameters
    ----------
    P : Polynomials
        From :func:`polynomials`.

    Returns
    -------
    float or numpy.ndarray or casadi expression
        w [m^2/s^2]; NaN (numpy) where there is no such real root.
    """
    disc = P.k1 * P.k1 - 4 * P.k2 * P.k0
    return 2 * P.k0 / (-P.k1 + _sqrt(disc))


# ---------------------------------------------------------------------------
# numpy route: every sign change of the Hurwitz conditions, exactly
# ---------------------------------------------------------------------------

def stable_ranges(M, C1, K0, K2, g, v_min=0.0, v_max=10.0):
    """The self-stable speed ranges, exactly.

    Every root has a negative real part within the returned ranges. They come
    from the exact sign changes of the Hurwitz conditions: their zeros are
    roots of quadratics in w = v^2, and between two of them the sign of every
    condition is that at the midpoint.

    Parameters
    ----------
    M, C1, K0, K2 : array_like or casadi matrix
        The Meijaard et al. (2007) matrices (kg m^2, kg m, kg m, kg), 2 x 2 or
        with leading batch dimensions ``(..., 2, 2)``.
    g : float
        Gravitational acceleration [m/s^2].
    v_min, v_max : float, optional
        The speed interval searched [m/s], 0 <= v_min <= v_max.

    Returns
    -------
    list of tuple
        [(lo, hi), ...] [m/s], increasing; empty if none.
    """
    M, C1, K0, K2 = (np.asarray(X, dtype=float)[None] for X in (M, C1, K0, K2))
    return stable_ranges_batch(M, C1, K0, K2, g, v_min, v_max)[0]


def weave_frequency_squared(P: Polynomials, w):
    """omega^2 = a1 / a3 where Delta3 = 0.

    There p has the factor s^2 + c with c = a1 / a3: c > 0 is a complex pair
    +-i omega on the imaginary axis (a weave crossing); c < 0 is two opposite
    real roots (not a crossing).

    Parameters
    ----------
    P : Polynomials
        From :func:`polynomials`.
    w : float or array_like
        Speed squared [m^2/s^2] at a zero of Delta3.

    Returns
    -------
    float or numpy.ndarray
        omega^2 [1/s^2].
    """
    return (P.c10 + P.c11 * w) / P.c3


def capsize_cubic_discriminant(P: Polynomials, w):
    """Discriminant of p(s) / s where a0 = 0.

    Negative iff the other three roots are one real root and a complex pair
    (the weave), so the root at zero is the capsize root.

    Parameters
    ----------
    P : Polynomials
        From :func:`polynomials`.
    w : float or array_like
        Speed squared [m^2/s^2] at a zero of a0.

    Returns
    -------
    float or numpy.ndarray
        The discriminant, scaled by powers of w (only its sign matters).
    """
    v2 = w
    a, b, c, d = P.a4, P.c3, P.c20 + P.c21 * v2, P.c10 + P.c11 * v2
    # b and d carry a factor v each: scale by v^2 = w consistently (b^2, b d, d^2)
    return (18 * a * b * c * d * v2 - 4 * b ** 3 * d * v2 * v2 + b * b * c * c * v2
            - 4 * a * c ** 3 - 27 * a * a * d * d * v2)


def critical_speeds(M, C1, K0, K2, g, v_max=np.inf):
    """Weave and capsize speeds from the Hurwitz polynomials, vectorised over
    leading batch dimensions.

    Weave speed: the zero of Delta3 where it turns positive with a complex
    pair on the imaginary axis there (:func:`weave_frequency_squared` > 0;
    Delta3 also vanishes where two real roots are opposite). Capsize speed:
    the zero of a0 where it turns negative while the other roots hold a
    complex pair (:func:`capsize_cubic_discriminant` < 0), so the real root
    crossing zero upwards is the capsize root. These are the
    ``bikemodels stability`` speeds (Meijaard et al. 2007 definitions)
    wherever the weave is a complex pair at its crossing; on bicycles without
    a self-stable range whose weave roots are still real where they cross
    zero (large front crowns) the eigenvalue route calls that crossing the
    weave's and this route reports neither. Stable ranges
    (:func:`stable_ranges`) agree in every case.

    Parameters
    ----------
    M, C1, K0, K2 : array_like or casadi matrix
        The Meijaard et al. (2007) matrices (kg m^2, kg m, kg m, kg), 2 x 2 or
        with leading batch dimensions ``(..., 2, 2)``.
    g : float
        Gravitational acceleration [m/s^2].
    v_max : float, optional
        Highest speed reported [m/s].

    Returns
    -------
    weave_speed, capsize_speed : float or None, or numpy.ndarray
        Speeds [m/s] in (0, v_max]; for one model None where there is none,
        for a batch arrays with NaN there.
    """
    P = polynomials(M, C1, K0, K2, g)
    with np.errstate(invalid="ignore", divide="ignore"):
        ww = weave_speed_squared(P)
        ok = np.isfinite(ww) & (ww > 0) & (weave_frequency_squared(P, ww) > 0)
        weave = np.where(ok, np.sqrt(np.where(ok, ww, 1.0)), np.nan)
        wc = capsize_speed_squared(P)
        ok = np.isfinite(wc) & (wc > 0) & (capsize_cubic_discriminant(P, wc) < 0)
        capsize = np.where(ok, np.sqrt(np.where(ok, wc, 1.0)), np.nan)
    weave = np.where(weave <= v_max, weave, np.nan)
    capsize = np.where(capsize <= v_max, capsize, np.nan)
    if weave.ndim == 0:
        return (None if np.isnan(weave) else float(weave),
                None if np.isnan(capsize) else float(capsize))
    return weave, capsize


def _quadratic_roots(c0, c1, c2):
    """Both roots of c0 + c1 w + c2 w^2, elementwise (NaN where complex or absent),
    by the cancellation-free formula."""
    c0, c1, c2 = np.broadcast_arrays(*(np.asarray(c, dtype=float) for c in (c0, c1, c2)))
    with np.errstate(invalid="ignore", divide="ignore"):
        disc = c1 * c1 - 4 * c2 * c0
        q = -0.5 * (c1 + np.where(c1 >= 0, 1.0, -1.0) * np.sqrt(disc))
        r1 = np.where(c2 != 0, q / c2, np.where(c1 != 0, -c0 / c1, np.nan))
        r2 = np.where((c2 != 0) & (q != 0), c0 / q, np.nan)
    return r1, r2


def stable_ranges_batch(M, C1, K0, K2, g, v_min=0.0, v_max=10.0):
    """:func:`stable_ranges` for a batch of models.

    Parameters
    ----------
    M, C1, K0, K2 : array_like or casadi matrix
        The Meijaard et al. (2007) matrices (kg m^2, kg m, kg m, kg), of shape (n, 2, 2).
    g : float
        Gravitational acceleration [m/s^2].
    v_min, v_max : float, optional
        The speed interval searched [m/s], 0 <= v_min <= v_max.

    Returns
    -------
    list of list of tuple
        The ranges [(lo, hi), ...] [m/s] of each model.
    """
    P = polynomials(M, C1, K0, K2, g)
    n = np.shape(P.a4)[0]
    zero = np.zeros(n)
    roots = []
    for c in ((P.k0, P.k1, P.k2), (P.c10, P.c11, zero), (P.c20, P.c21, zero),
              (P.d0, P.d1, P.d2)):
        roots += list(_quadratic_roots(*c))
    w = np.column_stack(roots)
    lo2, hi2 = v_min * v_min, v_max * v_max
    w = np.where(np.isfinite(w) & (w > lo2) & (w < hi2), w, np.nan)
    cuts = np.sort(np.sqrt(w), axis=1)  # NaN last
    cuts = np.column_stack([np.full(n, float(v_min)), cuts, np.full(n, np.nan)])
    count = np.isfinite(cuts).sum(axis=1)  # v_min and the interior cuts
    cuts[np.arange(n), count] = v_max
    mids = 0.5 * (cuts[:, :-1] + cuts[:, 1:])
    conds = np.array([np.asarray(c, dtype=float) * np.ones_like(mids)
                      for c in hurwitz_conditions(coefficients(_rows(P), mids))])
    stable = (conds > 0).all(axis=0)
    out = []
    for i in range(n):
        ranges = []
        for j in range(int(count[i])):
            if stable[i, j]:
                lo, hi = float(cuts[i, j]), float(cuts[i, j + 1])
                if ranges and ranges[-1][1] == lo:
                    ranges[-1] = (ranges[-1][0], hi)
                else:
                    ranges.append((lo, hi))
        out.append(ranges)
    return out


def _rows(P: Polynomials) -> Polynomials:
    """Polynomials with every coefficient as a column (broadcasts against (n, k) speeds)."""
    return Polynomials(*(np.asarray(getattr(P, f))[:, None] for f in P.__dataclass_fields__))
