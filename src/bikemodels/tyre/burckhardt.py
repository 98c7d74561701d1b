"""Burckhardt adhesion-slip curves and the four road grips of the BikeSafe paper.

Burckhardt (1993), *Fahrwerktechnik: Radschlupf-Regelsysteme*, Vogel, as
tabulated in Kiencke & Nielsen, *Automotive Control Systems*, 2nd ed. 2005::

    mu(s)   = c1 (1 - exp(-c2 s)) - c3 s           s = braking slip in [0, 1] = -kappa
    s_peak  = ln(c1 c2 / c3) / c2                   (dmu/ds = 0; clipped to [0, 1]; c3 = 0: 1)
    mu_peak = c1 (1 - c3 / (c1 c2)) - c3 s_peak
    mu(1)   = c1 (1 - exp(-c2)) - c3                (locked wheel, sliding)

The dry-asphalt row is verified in public ABS codes; the other rows are the
usual table (Burckhardt 1993, *Fahrwerktechnik: Radschlupf-Regelsysteme*,
as quoted by Kiencke & Nielsen, *Automotive Control Systems*, 2005).

Maier et al. (2017) describe each road by an adhesion coefficient mu_x,A,
the critical slip lambda_B,c at which it is reached and a sliding
coefficient mu_x,S, and use Burckhardt's formula to make a curve of them;
:func:`from_characteristics` solves for (c1, c2, c3) from those three
numbers. Their four grips are :data:`GRIPS`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ._checks import finite
from .grip_surfaces import GRIP_SURFACES

__all__ = ["Burckhardt", "Grip", "SURFACES", "GRIPS", "burckhardt_mu",
           "from_characteristics", "surface"]


@dataclass(frozen=True)
class Burckhardt:
    """One adhesion-slip curve ``mu(s) = c1 (1 - exp(-c2 s)) - c3 s`` (Burckhardt 1993).

    Parameters
    ----------
    c1 : float
        Curve height, > 0 (dimensionless).
    c2 : float
        Curve shape, > 0 (per unit slip).
    c3 : float
        Linear fall-off after the peak, >= 0 (dimensionless).
    name : str, optional
        A label (the surface).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the coefficient that is not finite or out of its range.
    """

    c1: float
    c2: float
    c3: float
    name: str = ""

    def __post_init__(self):
        for key in ("c1", "c2", "c3"):
            value = getattr(self, key)
            if not (math.isfinite(value) and (value > 0.0 if key != "c3" else value >= 0.0)):
                raise ParameterError(key, f"Burckhardt coefficient must be finite and "
                                          f"{'non-negative' if key == 'c3' else 'positive'}, "
                                          f"got {value!r}")

    def mu(self, s):
        """The adhesion coefficient at a braking slip.

        Parameters
        ----------
        s : float or array_like
            Braking slip in [0, 1] (s = -kappa, ISO-W; 1 is a locked wheel).

        Returns
        -------
        float or numpy.ndarray
            mu = Fx / Fz (dimensionless), broadcast over ``s``.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``s`` if it is not finite or outside [0, 1].
        """
        s = finite("s", s)
        if np.any((s < 0.0) | (s > 1.0)):
            raise ParameterError("s", "braking slip must lie in [0, 1] (s = -kappa)")
        return self.c1 * (1.0 - np.exp(-self.c2 * s)) - self.c3 * s

    @property
    def peak_slip(self) -> float:
        """Critical slip s_peak (closed form, clipped to [0, 1])."""
        if self.c3 == 0.0:
            return 1.0
        return float(min(max(math.log(self.c1 * self.c2 / self.c3) / self.c2, 0.0), 1.0))

    @property
    def peak_mu(self) -> float:
        """Adhesion coefficient at the critical slip."""
        return float(self.mu(self.peak_slip))

    @property
    def sliding_mu(self) -> float:
        """mu(1): the locked wheel."""
        return self.c1 * (1.0 - math.exp(-self.c2)) - self.c3

    @property
    def initial_slope(self) -> float:
        """dmu/ds at s = 0, c1 c2 - c3: the slip stiffness per unit load."""
        return self.c1 * self.c2 - self.c3


SURFACES = {
    "asphalt_dry": Burckhardt(1.2801, 23.99, 0.52, "asphalt, dry"),
    "asphalt_wet": Burckhardt(0.857, 33.822, 0.347, "asphalt, wet"),
    "concrete_dry": Burckhardt(1.1973, 25.168, 0.5373, "concrete, dry"),
    "cobblestone_dry": Burckhardt(1.3713, 6.4565, 0.6691, "cobblestone, dry"),
    "cobblestone_wet": Burckhardt(0.4004, 33.708, 0.1204, "cobblestone, wet"),
    "snow": Burckhardt(0.1946, 94.129, 0.0646, "snow"),
    "ice": Burckhardt(0.05, 306.39, 0.0, "ice"),
}


def surface(name_or_curve) -> Burckhardt:
    """A Burckhardt curve by name.

    Parameters
    ----------
    name_or_curve : str or Burckhardt or Grip
        A key of :data:`SURFACES` or :data:`GRIPS`, or a curve or grip itself.

    Returns
    -------
    Burckhardt

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``surface``, for an unknown name (the message lists the known
        ones).
    """
    if isinstance(name_or_curve, Burckhardt):
        return name_or_curve
    if isinstance(name_or_curve, Grip):
        return name_or_curve.curve
    key = str(name_or_curve)
    if key in SURFACES:
        return SURFACES[key]
    if key in GRIPS:
        return GRIPS[key].curve
    raise ParameterError("surface", f"unknown surface {key!r}; known: "
                                    f"{', '.join(list(SURFACES) + list(GRIPS))}")


def burckhardt_mu(s, surface_name):
    """The adhesion coefficient at a braking slip on a named surface or grip.

    Parameters
    ----------
    s : float or array_like
        Braking slip in [0, 1] (s = -kappa).
    surface_name : str or Burckhardt or Grip
        As for :func:`surface`.

    Returns
    -------
    float or numpy.ndarray
        mu (dimensionless).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        For an unknown surface, or ``s`` not finite or outside [0, 1].
    """
    return surface(surface_name).mu(s)


def from_characteristics(mu_adhesion, critical_slip, mu_sliding, name="") -> Burckhardt:
    """The Burckhardt curve through a road's three characteristic numbers
    (Maier et al. 2017): its peak ``mu_adhesion`` at ``critical_slip`` and its
    locked-wheel value ``mu_sliding``.

    From dmu/ds(s_c) = 0: c3 = c1 c2 exp(-c2 s_c). Then
    mu(s_c) = c1 (1 - exp(-c2 s_c)(1 + c2 s_c)) and
    mu(1) = c1 (1 - exp(-c2) - c2 exp(-c2 s_c)); their ratio fixes c2 (one
    root, found by bisection), then c1 and c3 follow.

    Parameters
    ----------
    mu_adhesion : float
        Peak adhesion coefficient mu_x,A, > 0.
    critical_slip : float
        Braking slip lambda_B,c of the peak, strictly between 0 and 1.
    mu_sliding : float
        Locked-wheel coefficient mu_x,S, between 0 and ``mu_adhesion``.
    name : str, optional
        A label for the curve.

    Returns
    -------
    Burckhardt

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the number out of range, or ``mu_sliding`` when no Burckhardt
        curve has that ratio with its peak at ``critical_slip``.
    """
    mu_a, s_c, mu_s = float(mu_adhesion), float(critical_slip), float(mu_sliding)
    if not (math.isfinite(mu_a) and mu_a > 0.0):
        raise ParameterError("mu_adhesion", f"must be positive, got {mu_adhesion!r}")
    if not (0.0 < s_c < 1.0):
        raise ParameterError("critical_slip", f"must lie strictly between 0 and 1, got "
                                              f"{critical_slip!r}")
    if not (0.0 < mu_s < mu_a):
        raise ParameterError("mu_sliding", f"must lie between 0 and mu_adhesion = {mu_a}, "
                                           f"got {mu_sliding!r}")

    def peak_factor(c2):  # mu(s_c) / c1
        return -math.expm1(-c2 * s_c) - c2 * s_c * math.exp(-c2 * s_c)

    def ratio(c2):  # mu(1) / mu(s_c)
        return (-math.expm1(-c2) - c2 * math.exp(-c2 * s_c)) / peak_factor(c2)

    # The ratio rises monotonically with c2, from (2 s_c - 1) / s_c^2 as
    # c2 -> 0 towards 1 as c2 -> infinity: bracket the root, then bisect.
    target = mu_s / mu_a
    lo, hi = 1e-3, 1.0
    while ratio(hi) <= target and hi < 1e5:
        hi *= 2.0
    if not (ratio(lo) < target < ratio(hi)):
        raise ParameterError("mu_sliding", f"no Burckhardt curve has mu_S/mu_A = {target:.4g} "
                                           f"with its peak at s = {s_c}")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if ratio(mid) < target:
            lo = mid
        else:
            hi = mid
    c2 = 0.5 * (lo + hi)
    c1 = mu_a / peak_factor(c2)
    c3 = c1 * c2 * math.exp(-c2 * s_c)
    return Burckhardt(c1, c2, c3, name)


@dataclass(frozen=True)
class Grip:
    """A road grip by its three characteristic numbers (Maier et al. 2017):
    adhesion coefficient mu_x,A, critical slip lambda_B,c, sliding
    coefficient mu_x,S; ``surface`` names the Burckhardt row it stands for."""

    name: str
    mu_adhesion: float
    critical_slip: float
    mu_sliding: float
    surface: str

    @property
    def curve(self) -> Burckhardt:
        """The Burckhardt curve through the three numbers."""
        return from_characteristics(self.mu_adhesion, self.critical_slip, self.mu_sliding,
                                    self.name)


def _grip(name, surface_name):
    curve = SURFACES[surface_name]
    return Grip(name, curve.peak_mu, curve.peak_slip, curve.sliding_mu, surface_name)


# The grips' surfaces, and why those: grip_surfaces.py.
GRIPS = {name: _grip(name, surface_name) for name, surface_name in GRIP_SURFACES.items()}
