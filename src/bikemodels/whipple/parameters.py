"""Parameter sets of the Whipple bicycle with crowned (toroidal) tyres.

A parameter set is a :class:`WhippleParameters`: 26 numbers of Meijaard et
al. (2007), Table 1, followed by the two tyre crown radii. The generated C
code takes them as one flat array in the order of :data:`PARAMETER_NAMES`
(see :meth:`WhippleParameters.to_array`). Every set is validated when it is
built, whatever the route (constructor, :meth:`~WhippleParameters.replace`,
:meth:`~WhippleParameters.from_dict`, and the files read by
:func:`bikemodels.whipple.readers.load_parameters`).

Limits
------
Every value must lie inside :data:`LIMITS` (name -> (lowest, highest)):
lengths 1 mm to 1 km, masses 1 mg to 1000 t, inertias up to 1e6 kg m^2, g
from 1e-3 to 1e3 m/s^2. Far outside what any bicycle is, these bounds keep
the linearised matrices and their eigenvalues finite in double precision.

Inertia rule
------------
Each body's inertia must be positive definite (else
:class:`~bikemodels.errors.ParameterError`). Principal moments that break
the triangle inequality ``I1 + I2 >= I3`` are not a rigid body, but
measured inertias of flat bodies miss it by a few per cent (measurement
error; BicycleParameters' Browser, Yellow and Yellowrev): such a set is
accepted with one :class:`~bikemodels.errors.InertiaWarning` naming the
bodies, their moments and the margin; ``strict_inertia=True`` makes it a
:class:`~bikemodels.errors.ParameterError`.

Crown radius rule
-----------------
The contact point is ``P = centre + (r - rc) g + rc d``; it is defined for
any finite ``rc >= 0`` while the wheel plane is not horizontal, and
``rc > r`` (a barrel-shaped roller) is allowed. We require
``0 <= rc <= 100 r``: beyond that the tyre is effectively a cylinder, whose
line contact this point-contact model does not represent, and ``P`` becomes
the difference of two large, nearly cancelling terms.
"""
from __future__ import annotations

import dataclasses
import json
import math
import numbers
import os
import sys
import warnings
from dataclasses import InitVar, dataclass
from importlib import resources

import numpy as np

from ..errors import InertiaWarning, ParameterError


def _parameter_table():
    """(name, unit, meaning) in the order of the generated C's parameter array,
    as codegen/whipple_toroidal.py states them. Read from the generated
    manifest (package data), so the table is written once; the compiled
    model carries the same manifest, and ``Whipple`` checks that they agree."""
    text = (resources.files("bikemodels._generated")
            .joinpath("whipple_toroidal_manifest.json").read_text(encoding="utf-8"))
    return tuple((d["name"], d["unit"], d["meaning"]) for d in json.loads(text)["parameters"])


_TABLE = _parameter_table()
PARAMETER_NAMES = tuple(name for name, _, _ in _TABLE)
PARAMETER_UNITS = {name: unit for name, unit, _ in _TABLE}
PARAMETER_MEANINGS = {name: meaning for name, _, meaning in _TABLE}

# Parameters that may be left out, with their defaults.
CROWN_DEFAULTS = {"rcR": 0.0, "rcF": 0.0}

_POSITIVE = ("w", "g", "rR", "mR", "mB", "mH", "rF", "mF")

# Bounds of every value (lowest, highest), in the units of PARAMETER_UNITS.
# Far outside any bicycle; they keep M, C1, K0, K2 and the eigenvalues
# finite in double precision (e.g. rR = 1e-200 would give NaN eigenvalues).
_LENGTH, _MASS, _INERTIA = 1e3, 1e6, 1e6
LIMITS = {
    **{n: (1e-3, _LENGTH) for n in ("w", "rR", "rF")},
    **{n: (-_LENGTH, _LENGTH) for n in ("c", "xB", "zB", "xH", "zH")},
    **{n: (1e-6, _MASS) for n in ("mR", "mB", "mH", "mF")},
    **{n: (-_INERTIA, _INERTIA) for n in ("IRxx", "IRyy", "IBxx", "IByy", "IBzz", "IBxz",
                                          "IHxx", "IHyy", "IHzz", "IHxz", "IFxx", "IFyy")},
    "g": (1e-3, 1e3),
}  # lam: |lam| < pi/2; crown radii: 0 <= rc <= 100 r (below)
_CROWNS = (("rcR", "rR"), ("rcF", "rF"))
_CROWN_MAX_RATIO = 100.0
_TRIANGLE_RTOL = 1e-9
# Inertia matrix entries of each body: xx, yy, zz, xz (wheels: zz = xx, no xz).
_BODIES = (
    ("rear wheel", ("IRxx", "IRyy", "IRxx", None)),
    ("rear frame", ("IBxx", "IByy", "IBzz", "IBxz")),
    ("front frame", ("IHxx", "IHyy", "IHzz", "IHxz")),
    ("front wheel", ("IFxx", "IFyy", "IFxx", None)),
)


@dataclass(frozen=True)
class WhippleParameters:
    """One validated parameter set of the Whipple bicycle with crowned tyres.

    Axes are Meijaard's: x forward, y right, z down (so heights above the
    ground are negative). Meijaard et al. (2007) symbol in brackets; SI units.

    Attributes
    ----------
    w : float
        wheelbase [w], m
    c : float
        trail [c], m
    lam : float
        steer axis tilt from vertical [lambda], rad; pi/2 minus head angle
    g : float
        gravitational acceleration [g], m/s^2
    rR : float
        rear wheel radius [r_R], m
    mR : float
        rear wheel mass [m_R], kg
    IRxx : float
        rear wheel inertia about a diameter [I_Rxx], kg m^2
    IRyy : float
        rear wheel inertia about the axle [I_Ryy], kg m^2
    xB : float
        rear frame (with rider) centre of mass, forward [x_B], m
    zB : float
        rear frame (with rider) centre of mass, down [z_B], m
    mB : float
        rear frame (with rider) mass [m_B], kg
    IBxx : float
        rear frame inertia about its centre of mass [I_Bxx], kg m^2
    IByy : float
        the same [I_Byy], kg m^2
    IBzz : float
        the same [I_Bzz], kg m^2
    IBxz : float
        the same, product of inertia [I_Bxz], kg m^2
    xH : float
        front frame (fork and handlebar) centre of mass, forward [x_H], m
    zH : float
        front frame centre of mass, down [z_H], m
    mH : float
        front frame mass [m_H], kg
    IHxx : float
        front frame inertia about its centre of mass [I_Hxx], kg m^2
    IHyy : float
        the same [I_Hyy], kg m^2
    IHzz : float
        the same [I_Hzz], kg m^2
    IHxz : float
        the same, product of inertia [I_Hxz], kg m^2
    rF : float
        front wheel radius [r_F], m
    mF : float
        front wheel mass [m_F], kg
    IFxx : float
        front wheel inertia about a diameter [I_Fxx], kg m^2
    IFyy : float
        front wheel inertia about the axle [I_Fyy], kg m^2
    rcR : float
        rear tyre crown radius (not in Meijaard; 0 is his knife-edge
        wheel), m
    rcF : float
        front tyre crown radius, m

    Raises
    ------
    ~bikemodels.errors.ParameterError
        On a non-numeric or non-finite value, a non-positive mass, radius,
        wheelbase or ``g``, ``|lam| >= pi/2``, a crown radius outside
        ``[0, 100 r]``, a value outside :data:`LIMITS`, or an inertia matrix
        that is not positive definite; with ``strict_inertia=True`` (a
        keyword of the constructor, not a field) also on what warns below.

    Warns
    -----
    ~bikemodels.errors.InertiaWarning
        Once, for principal moments that break the triangle inequality
        ``I1 + I2 >= I3`` (measured inertias do).
    """

    w: float
    c: float
    lam: float
    g: float
    rR: float
    mR: float
    IRxx: float
    IRyy: float
    xB: float
    zB: float
    mB: float
    IBxx: float
    IByy: float
    IBzz: float
    IBxz: float
    xH: float
    zH: float
    mH: float
    IHxx: float
    IHyy: float
    IHzz: float
    IHxz: float
    rF: float
    mF: float
    IFxx: float
    IFyy: float
    rcR: float = 0.0
    rcF: float = 0.0
    strict_inertia: InitVar[bool] = False

    def __post_init__(self, strict_inertia=False):
        for name in PARAMETER_NAMES:
            object.__setattr__(self, name, _as_float(name, getattr(self, name)))
        _validate(self, bool(strict_inertia))

    # -- conversions ---------------------------------------------------
    def to_array(self) -> np.ndarray:
        """The values as one array, for the compiled model.

        Returns
        -------
        numpy.ndarray
            A new float64 array in the order of :data:`PARAMETER_NAMES` (SI units).
        """
        return np.array([getattr(self, n) for n in PARAMETER_NAMES], dtype=np.float64)

    def to_dict(self) -> dict:
        """The values by name.

        Returns
        -------
        dict
            ``{name: value}`` in the order of :data:`PARAMETER_NAMES` (SI units).
        """
        return {n: getattr(self, n) for n in PARAMETER_NAMES}

    @classmethod
    def from_dict(cls, mapping, source=None, *, strict_inertia=False) -> "WhippleParameters":
        """Build a parameter set from ``{name: value}``.

        Crown radii may be left out (default 0); every other parameter is
        required and unknown names are errors.

        Parameters
        ----------
        mapping : dict
            Values by the names of :data:`PARAMETER_NAMES` (SI units).
        source : str, optional
            Where the values came from (e.g. a path), appended to error messages.
        strict_inertia : bool, optional
            Refuse inertias that break the triangle inequality (see the class).

        Returns
        -------
        WhippleParameters
            The validated set.

        Raises
        ------
        bikemodels.errors.ParameterError
            Naming an unknown or missing parameter, or the first invalid value (see
            the class), with ``source`` in the message.
        """
        where = f" (in {source})" if source is not None else ""
        unknown = [k for k in mapping if k not in PARAMETER_NAMES]
        if unknown:
            raise ParameterError(unknown[0], f"unknown parameter{where}; expected "
                                 f"names from {', '.join(PARAMETER_NAMES)}")
        values = {**CROWN_DEFAULTS, **mapping}
        missing = [n for n in PARAMETER_NAMES if n not in values]
        if missing:
            raise ParameterError(missing[0], f"missing{where}; no value for "
                                 f"{', '.join(missing)}")
        try:
            return cls(**values, strict_inertia=strict_inertia)
        except ParameterError as exc:
            raise relocated_error(exc, where) from None

    def replace(self, *, strict_inertia=False, **changes) -> "WhippleParameters":
        """A copy with some parameters changed, validated like a new set.

        Parameters
        ----------
        strict_inertia : bool, optional
            Refuse inertias that break the triangle inequality (see the class).
        **changes : float
            New values by parameter name (SI units).

        Returns
        -------
        WhippleParameters
            The new set; this one is unchanged.

        Raises
        ------
        bikemodels.errors.ParameterError
            Naming an unknown parameter or the first invalid value.
        """
        for name in changes:
            if name not in PARAMETER_NAMES:
                raise ParameterError(name, "unknown parameter; expected names from "
                                     + ", ".join(PARAMETER_NAMES))
        return dataclasses.replace(self, **changes, strict_inertia=strict_inertia)

    def with_crowns(self, rear=None, front=None) -> "WhippleParameters":
        """A copy with the rear and/or front tyre crown radius set.

        Parameters
        ----------
        rear, front : float, optional
            Crown radius rcR / rcF [m], 0 for a knife edge; None keeps the value.

        Returns
        -------
        WhippleParameters
            The new set.

        Raises
        ------
        bikemodels.errors.ParameterError
            If a radius is not finite or outside [0, 100 x its wheel radius].
        """
        changes = {k: v for k, v in (("rcR", rear), ("rcF", front)) if v is not None}
        return self.replace(**changes)

    @classmethod
    def benchmark(cls) -> "WhippleParameters":
        """The benchmark bicycle of Meijaard et al. (2007) Table 1, knife-edge tyres.

        Returns
        -------
        WhippleParameters
            Table 1's values with rcR = rcF = 0.
        """
        return cls(
            w=1.02, c=0.08, lam=math.pi / 10, g=9.81,
            rR=0.3, mR=2.0, IRxx=0.0603, IRyy=0.12,
            xB=0.3, zB=-0.9, mB=85.0, IBxx=9.2, IByy=11.0, IBzz=2.8, IBxz=2.4,
            xH=0.9, zH=-0.7, mH=4.0,
            IHxx=0.05892, IHyy=0.06, IHzz=0.00708, IHxz=-0.00756,
            rF=0.35, mF=3.0, IFxx=0.1405, IFyy=0.28,
            rcR=0.0, rcF=0.0,
        )


# -- validation ----------------------------------------------------------
def _as_float(name, value):
    # bool is an int subclass, and numpy's bool is not numbers.Real: both refused.
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ParameterError(name, f"must be a real number, got {short_repr(value)} "
                             f"({type(value).__name__})")
    try:
        value = float(value)
    except OverflowError:  # an int beyond double precision
        raise ParameterError(name, f"must be finite, got an integer of "
                             f"{len(str(abs(int(value))))} digits") from None
    if not math.isfinite(value):
        raise ParameterError(name, f"must be finite, got {value!r}")
    return value


def short_repr(value, limit=60):
    """``repr`` of a value cut to one short line, for error messages.

    Parameters
    ----------
    value : object
        Anything; an integer of more than 60 digits is described by its length.
    limit : int, optional
        Longest result, in characters (the cut ends in "...").

    Returns
    -------
    str
    """
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 10 ** 60:
        return f"an integer of {len(str(abs(value)))} digits"
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _validate(p, strict_inertia=False):
    for name in _POSITIVE:
        if not getattr(p, name) > 0.0:
            raise ParameterError(name, f"must be > 0 {PARAMETER_UNITS[name]}, "
                                 f"got {getattr(p, name)!r}")
    if not -math.pi / 2 < p.lam < math.pi / 2:
        raise ParameterError("lam", f"must be in (-pi/2, pi/2) rad, got {p.lam!r}")
    for name, (lo, hi) in LIMITS.items():
        value = getattr(p, name)
        if not lo <= value <= hi:
            unit = PARAMETER_UNITS[name]
            raise ParameterError(name, f"must be between {lo:g} and {hi:g} {unit} (the "
                                 "model's limits: far outside any bicycle, and needed to "
                                 f"keep its matrices finite), got {value!r}")
    for crown, radius in _CROWNS:
        rc, r = getattr(p, crown), getattr(p, radius)
        bound = _CROWN_MAX_RATIO * r
        if not 0.0 <= rc <= bound:
            raise ParameterError(crown, f"must be in [0, {_CROWN_MAX_RATIO:g}*{radius}]"
                                 f" = [0, {bound:g}] m (0 = knife edge; above {radius} "
                                 f"is a barrel-shaped roller), got {rc!r}")
    broken = [b for b in (_check_inertia(p, body, entries, strict_inertia)
                          for body, entries in _BODIES) if b]
    if broken:
        warnings.warn(InertiaWarning(
            "; ".join(broken) + ": not a rigid body's inertia, but accepted as "
            "measurement error (strict_inertia=True / --strict-inertia refuses it)"),
            stacklevel=_caller_level())


def _caller_level():
    """stacklevel of the first frame outside bikemodels (and dataclass code)."""
    internal = (os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                dataclasses.__file__, "<")
    frame, level = sys._getframe(1), 1
    while frame is not None and frame.f_code.co_filename.startswith(internal):
        frame, level = frame.f_back, level + 1
    return level


def _check_inertia(p, body, entries, strict=False):
    """Positive definite (else an error); principal moments obeying
    I1 + I2 >= I3 (else an error if ``strict``, or the text for a warning)."""
    xx, yy, zz, xz = entries
    ixz = getattr(p, xz) if xz else 0.0
    matrix = np.array([[getattr(p, xx), 0.0, ixz],
                       [0.0, getattr(p, yy), 0.0],
                       [ixz, 0.0, getattr(p, zz)]])
    moments, axes = np.linalg.eigh(matrix)  # ascending
    shown = ", ".join(f"{m:.6g}" for m in moments)
    if xz is None:
        rule = (f"the {body} inertia diag({xx}, {yy}, {xx}) must be positive definite "
                f"with principal moments obeying I1 + I2 >= I3, i.e. {xx} > 0 and "
                f"0 < {yy} <= 2 {xx}")
    else:
        rule = (f"the {body} inertia ({xx}, {yy}, {zz}, {xz}) must be positive "
                f"definite ({xx} > 0, {zz} > 0, {xx} {zz} > {xz}^2, {yy} > 0) with "
                f"principal moments obeying I1 + I2 >= I3 ({yy} <= {xx} + {zz} and "
                f"sqrt(({xx} - {zz})^2 + 4 {xz}^2) <= {yy})")
    rule += f"; principal moments are {shown} kg m^2"
    if moments[0] <= 0.0:
        # The first non-positive diagonal entry, else the product term is too big.
        culprit = next((n for n in (xx, yy, zz) if getattr(p, n) <= 0.0), xz or xx)
        raise ParameterError(culprit, rule)
    slack = moments[0] + moments[1] - moments[2]
    if slack < -_TRIANGLE_RTOL * moments.sum():
        if not strict:
            return (f"the {body} principal moments {moments[0]:.6g} + {moments[1]:.6g} < "
                    f"{moments[2]:.6g} kg m^2 break I1 + I2 >= I3 by {-slack:.4g} kg m^2 "
                    f"({-100 * slack / moments[2]:.3g} % of the largest)")
        # Name the entry behind the largest moment: yy if that axis is y,
        # else the larger in-plane diagonal entry.
        if abs(axes[1, 2]) > 0.5:
            culprit = yy
        else:
            culprit = xx if getattr(p, xx) >= getattr(p, zz) else zz
        raise ParameterError(culprit, rule + " (strict_inertia: the triangle inequality "
                             "is enforced)")
    return None


def relocated_error(exc, where):
    """The same ParameterError with a location appended to its message.

    Parameters
    ----------
    exc : bikemodels.errors.ParameterError
        The error raised while validating.
    where : str
        Text to append, e.g. " (in bike.toml)".

    Returns
    -------
    bikemodels.errors.ParameterError
        A new error naming the same parameter.
    """
    prefix = f"parameter {exc.parameter!r}: "
    message = str(exc)
    message = message[len(prefix):] if message.startswith(prefix) else message
    return ParameterError(exc.parameter, message + where)
