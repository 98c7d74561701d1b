"""Parameter sets of the Whipple bicycle with crowned (toroidal) tyres.

A parameter set is a :class:`WhippleParameters`: 26 numbers of Meijaard et
al. (2007), Table 1, followed by the two tyre crown radii. The generated C
code takes them as one flat array in the order of :data:`PARAMETER_NAMES`
(see :meth:`WhippleParameters.to_array`). Every set is validated when it is
built, whatever the route (constructor, :meth:`~WhippleParameters.replace`,
:meth:`~WhippleParameters.from_dict`, :func:`load_parameters`).

Files (:func:`load_parameters`, chosen by extension)
----------------------------------------------------
``.toml``
    A flat table of our parameter names (or the same names under a
    ``[values]`` table). Unknown keys are errors.
``.yml`` / ``.yaml``
    BicycleParameters' parameter-set layout (``parameterization``,
    ``parameters``, ``rider``, ``description`` and a ``values:`` mapping of
    benchmark names; ``parameterization`` must be ``benchmark``), or a flat
    mapping of the names, as in BicycleParameters' older test sets.
``.txt``
    BicycleParameters' benchmark text format (``<Bike>Benchmark.txt``): one
    ``name = value`` or ``name = value+/-uncertainty`` per line; ``#`` starts
    a comment. Uncertainties are checked to be numbers, then dropped.
    Unlike BicycleParameters we do not average comma-separated values (a
    feature of its measured-data files) and we reject duplicate keys.
    Missing ``g`` defaults to 9.81 m/s^2 in this format only, because
    BicycleParameters writes some sets (e.g. rider-combined ones) without it.

Files must be regular files (not a directory, device or named pipe) of at
most :data:`MAX_FILE_BYTES` bytes; a number may have at most
:data:`MAX_NUMBER_CHARS` characters; YAML may nest at most
:data:`MAX_YAML_DEPTH` collections and may not use aliases (``*name``).

In every format missing crown radii default to 0 (knife-edge tyres); any
other missing parameter is an error. In the two BicycleParameters formats
(``.txt``, ``.yml``/``.yaml``) the keys in :data:`IGNORED_KEYS` are skipped:
they describe things this model does not use, or that it assumes (lateral
symmetry, axisymmetric wheels), in which case the value must agree with the
assumption.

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
import math
import numbers
import os
import re
import sys
import tomllib
import warnings
from dataclasses import InitVar, dataclass
from pathlib import Path

import numpy as np
import yaml

from .._native import whipple_toroidal as _native
from ..errors import BikemodelsError, FileFormatError, InertiaWarning, ParameterError
from ..files import read_regular_file

# name, unit, meaning in the order of the generated C's parameter array, as
# codegen/whipple_toroidal.py states them (read from the generated manifest,
# so the table is written once).
_TABLE = tuple((d["name"], d["unit"], d["meaning"])
               for d in _native.NativeModel().manifest["parameters"])
PARAMETER_NAMES = tuple(name for name, _, _ in _TABLE)
PARAMETER_UNITS = {name: unit for name, unit, _ in _TABLE}
PARAMETER_MEANINGS = {name: meaning for name, _, meaning in _TABLE}

# Parameters that may be left out, with their defaults.
CROWN_DEFAULTS = {"rcR": 0.0, "rcF": 0.0}
TEXT_DEFAULTS = {**CROWN_DEFAULTS, "g": 9.81}  # BicycleParameters .txt only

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
#: Largest parameter file read [bytes].
MAX_FILE_BYTES = 1_000_000
#: Longest number (characters) in a parameter file.
MAX_NUMBER_CHARS = 64
#: Deepest nesting of YAML collections (BicycleParameters' layout needs 2).
MAX_YAML_DEPTH = 4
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

# Keys BicycleParameters writes that this model skips. "why" is the note;
# "equals" names what the value must equal for skipping to be right
# (another key, or 0.0 for quantities the symmetric model assumes zero).
_PARTS = ("G", "S")  # handlebar and fork measured apart; H is their union
_PART_KEYS = ("m{}", "x{}", "y{}", "z{}", "I{}xx", "I{}yy", "I{}zz", "I{}xz", "I{}xy",
              "I{}yz")
IGNORED_KEYS = {
    "v": {"why": "forward speed: a state, not a parameter", "equals": None},
    **{k.format(p): {"why": f"part {p} of the front frame H, already lumped into H",
                     "equals": None} for p in _PARTS for k in _PART_KEYS},
    "IRzz": {"why": "axisymmetric rear wheel: IRzz = IRxx", "equals": "IRxx"},
    "IFzz": {"why": "axisymmetric front wheel: IFzz = IFxx", "equals": "IFxx"},
    **{f"y{b}": {"why": "laterally symmetric bicycle: centre of mass in the x-z plane",
                 "equals": 0.0} for b in ("B", "H")},
    **{f"I{b}{ax}": {"why": "laterally symmetric bicycle: no products of inertia with y",
                     "equals": 0.0} for b in ("R", "B", "H", "F") for ax in ("xy", "yz")},
}
# Top-level keys of BicycleParameters' YAML layout besides ``values``.
_YAML_METADATA = ("parameterization", "parameters", "rider", "description")

# A plain decimal number, as BicycleParameters writes them (no '_', no hex).
_NUMBER = re.compile(
    r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity)", re.IGNORECASE)


@dataclass(frozen=True)
class WhippleParameters:
    """One validated parameter set of the Whipple bicycle with crowned tyres.

    Axes are Meijaard's: x forward, y right, z down (so heights above the
    ground are negative). Meijaard et al. (2007) symbol in brackets; SI units.

    Attributes
    ----------
    w : wheelbase [w], m
    c : trail [c], m
    lam : steer axis tilt from vertical [lambda], rad; pi/2 minus head angle
    g : gravitational acceleration [g], m/s^2
    rR : rear wheel radius [r_R], m
    mR : rear wheel mass [m_R], kg
    IRxx, IRyy : rear wheel inertia about a diameter and about the axle
        [I_Rxx, I_Ryy], kg m^2
    xB, zB : rear frame (with rider) centre of mass [x_B, z_B], m
    mB : rear frame (with rider) mass [m_B], kg
    IBxx, IByy, IBzz, IBxz : rear frame inertia about its centre of mass
        [I_Bxx, I_Byy, I_Bzz, I_Bxz], kg m^2
    xH, zH : front frame (fork and handlebar) centre of mass [x_H, z_H], m
    mH : front frame mass [m_H], kg
    IHxx, IHyy, IHzz, IHxz : front frame inertia about its centre of mass
        [I_Hxx, I_Hyy, I_Hzz, I_Hxz], kg m^2
    rF : front wheel radius [r_F], m
    mF : front wheel mass [m_F], kg
    IFxx, IFyy : front wheel inertia about a diameter and about the axle
        [I_Fxx, I_Fyy], kg m^2
    rcR, rcF : rear and front tyre crown radii (not in Meijaard; 0 is his
        knife-edge wheel), m

    Raises :class:`~bikemodels.errors.ParameterError` on a non-numeric or
    non-finite value, a non-positive mass, radius, wheelbase or ``g``,
    ``|lam| >= pi/2``, a crown radius outside ``[0, 100 r]``, a value
    outside :data:`LIMITS`, or an inertia matrix that is not positive
    definite. Principal moments that break the triangle inequality
    ``I1 + I2 >= I3`` give one :class:`~bikemodels.errors.InertiaWarning`
    (measured inertias do), or a ``ParameterError`` with
    ``strict_inertia=True`` (a keyword of the constructor, not a field).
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
        """A new float64 array in the order of :data:`PARAMETER_NAMES`."""
        return np.array([getattr(self, n) for n in PARAMETER_NAMES], dtype=np.float64)

    def to_dict(self) -> dict:
        """``{name: value}`` in the order of :data:`PARAMETER_NAMES`."""
        return {n: getattr(self, n) for n in PARAMETER_NAMES}

    @classmethod
    def from_dict(cls, mapping, source=None, *, strict_inertia=False) -> "WhippleParameters":
        """Build from ``{name: value}``; ``source`` (e.g. a path) goes in errors.

        Crown radii may be left out (default 0); every other parameter is
        required and unknown names are errors (:class:`ParameterError`).
        ``strict_inertia``: see the class docstring.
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
            raise _relocated(exc, where) from None

    def replace(self, *, strict_inertia=False, **changes) -> "WhippleParameters":
        """A copy with some parameters changed, validated like a new set."""
        for name in changes:
            if name not in PARAMETER_NAMES:
                raise ParameterError(name, "unknown parameter; expected names from "
                                     + ", ".join(PARAMETER_NAMES))
        return dataclasses.replace(self, **changes, strict_inertia=strict_inertia)

    def with_crowns(self, rear=None, front=None) -> "WhippleParameters":
        """A copy with the rear and/or front crown radius set (None: keep)."""
        changes = {k: v for k, v in (("rcR", rear), ("rcF", front)) if v is not None}
        return self.replace(**changes)

    @classmethod
    def benchmark(cls) -> "WhippleParameters":
        """Meijaard et al. (2007) Table 1, with knife-edge tyres (rcR = rcF = 0)."""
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
        raise ParameterError(name, f"must be a real number, got {_short(value)} "
                             f"({type(value).__name__})")
    try:
        value = float(value)
    except OverflowError:  # an int beyond double precision
        raise ParameterError(name, f"must be finite, got an integer of "
                             f"{len(str(abs(int(value))))} digits") from None
    if not math.isfinite(value):
        raise ParameterError(name, f"must be finite, got {value!r}")
    return value


def _short(value, limit=60):
    """repr of a value, cut to ``limit`` characters (messages stay one short line)."""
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


def _relocated(exc, where):
    """The same ParameterError with a location appended to its message."""
    prefix = f"parameter {exc.parameter!r}: "
    message = str(exc)
    message = message[len(prefix):] if message.startswith(prefix) else message
    return ParameterError(exc.parameter, message + where)


# -- files -----------------------------------------------------------------
def load_parameters(path, *, strict_inertia=False) -> WhippleParameters:
    """Read a parameter set from a ``.toml``, ``.yml``/``.yaml`` or ``.txt`` file.

    See the module docstring for the formats and limits; ``strict_inertia``
    as for :class:`WhippleParameters`. Raises
    :class:`~bikemodels.errors.FileFormatError` (file, line, key) for a file
    that cannot be read or parsed, an unknown or duplicate key, a value that
    is not a plain number, or a missing parameter; and
    :class:`~bikemodels.errors.ParameterError` (with the file and line) for a
    value outside its physical range.
    """
    if isinstance(path, (str, os.PathLike)) and os.fspath(path) in ("", b""):
        raise BikemodelsError("parameter file: the file name is empty")
    path = Path(path)
    readers = {".toml": _read_toml, ".yml": _read_yaml, ".yaml": _read_yaml,
               ".txt": _read_text}
    reader = readers.get(path.suffix.lower())
    if reader is None:
        raise FileFormatError(path, None, f"unsupported extension {path.suffix!r}; "
                              "expected .toml, .yml, .yaml or .txt")
    text = read_text_file(path)
    _check_number_lengths(path, text)
    values, lines, defaults = reader(path, text)
    return _build(path, values, lines, defaults, strict_inertia)


def read_text_file(path, limit=MAX_FILE_BYTES):
    """The UTF-8 text of a regular file of at most ``limit`` bytes.

    Devices (/dev/zero), named pipes and directories are refused before
    they are opened (opening a pipe would block); errors are
    FileFormatError naming the file.
    """
    data = read_regular_file(path, limit, "MAX_FILE_BYTES")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FileFormatError(path, None, f"not UTF-8 text ({exc.reason} at byte "
                              f"{exc.start})") from None


def _check_number_lengths(path, text):
    """No run of digits longer than MAX_NUMBER_CHARS (a 400-digit integer
    is no parameter, and int/float conversion of huge ones is slow)."""
    found = re.search(r"\d{%d,}" % (MAX_NUMBER_CHARS + 1), text)
    if found:
        line = text.count("\n", 0, found.start()) + 1
        run = re.match(r"\d+", text[found.start():]).group(0)
        raise FileFormatError(path, line, f"a number of {len(run)} digits; numbers are "
                              f"limited to {MAX_NUMBER_CHARS} characters")


def _build(path, values, lines, defaults, strict_inertia=False):
    """Check the keys of a file's ``{name: value}`` and build the set."""
    missing = [n for n in PARAMETER_NAMES if n not in values and n not in defaults]
    if missing:
        raise FileFormatError(path, None, "missing parameter(s) "
                              + ", ".join(missing), key=missing[0])
    try:
        return WhippleParameters(**{**defaults, **values}, strict_inertia=strict_inertia)
    except ParameterError as exc:
        line = lines.get(exc.parameter)
        where = f" (in {path}, line {line})" if line else f" (in {path})"
        raise _relocated(exc, where) from None


def _keep(path, key, line, value, values, lines, extras=None):
    """Store one key/value of a file; a known extra goes to ``extras``.

    ``extras`` is None for our own format (TOML), where every extra key is
    an error.
    """
    if key in PARAMETER_NAMES:
        values[key], lines[key] = value, line
        return
    extra = IGNORED_KEYS.get(key) if extras is not None else None
    if extra is None:
        raise FileFormatError(path, line, "unknown key; expected one of "
                              + ", ".join(PARAMETER_NAMES), key=key)
    extras.append((key, line, value, extra))


def _check_extras(path, values, extras):
    """Skipped keys whose value the model assumes must agree with it."""
    for key, line, value, extra in extras:
        equals = extra["equals"]
        if equals is None:
            continue
        target = values.get(equals) if isinstance(equals, str) else equals
        if target is None:
            continue  # the compared parameter is missing: reported later
        if not math.isclose(value, target, rel_tol=1e-9, abs_tol=0.0):
            wanted = f"{equals} ({target!r})" if isinstance(equals, str) else repr(target)
            raise FileFormatError(path, line, f"must equal {wanted}, got {value!r}: "
                                  "this model assumes " + extra["why"], key=key)


def _number(path, line, key, raw):
    """A plain float from text; anything else is a format error at ``line``."""
    if len(raw) > MAX_NUMBER_CHARS:
        raise FileFormatError(path, line, f"value of {len(raw)} characters; numbers are "
                              f"limited to {MAX_NUMBER_CHARS}", key=key)
    if not _NUMBER.fullmatch(raw):
        raise FileFormatError(path, line, f"value {_short(raw)} is not a plain number",
                              key=key)
    return float(raw)


def _read_text(path, text):
    """BicycleParameters' ``name = value[+/-uncertainty]`` lines."""
    values, lines, seen, extras = {}, {}, {}, []
    for number, raw in enumerate(text.splitlines(), start=1):
        content = raw.split("#", 1)[0].strip()
        if not content:
            continue
        key, sep, rest = content.partition("=")
        key, rest = key.strip(), rest.strip()
        if not sep or not re.fullmatch(r"[A-Za-z_]\w*", key):
            raise FileFormatError(path, number, f"expected 'name = value' or 'name = "
                                  f"value+/-uncertainty', got {_short(content)}")
        if key in seen:
            raise FileFormatError(path, number, f"duplicate key: first on line "
                                  f"{seen[key]}, again on line {number}", key=key)
        seen[key] = number
        if "," in rest:
            raise FileFormatError(path, number, "one value per key: comma-separated "
                                  "values (averaged in BicycleParameters' measured "
                                  "data files) are not accepted", key=key)
        nominal, pm, spread = (s.strip() for s in rest.partition("+/-"))
        value = _number(path, number, key, nominal)
        if pm and not (_NUMBER.fullmatch(spread) and float(spread) >= 0.0):
            raise FileFormatError(path, number, f"uncertainty {_short(spread)} is not a "
                                  "non-negative plain number", key=key)
        _keep(path, key, number, value, values, lines, extras)
    _check_extras(path, values, extras)
    return values, lines, TEXT_DEFAULTS


def _read_toml(path, text):
    """A flat table of parameter names, or the same names under ``[values]``."""
    lines, duplicate = _toml_key_lines(text)
    try:
        data = tomllib.loads(text)
    except RecursionError:
        raise FileFormatError(path, None, "invalid TOML: arrays or tables nested too "
                              "deeply") from None
    except tomllib.TOMLDecodeError as exc:
        if duplicate:
            key, first, again = duplicate
            raise FileFormatError(path, again, f"duplicate key: first on line {first}, "
                                  f"again on line {again}", key=key) from None
        found = re.search(r"line (\d+)", str(exc))
        raise FileFormatError(path, int(found.group(1)) if found else None,
                              f"invalid TOML: {exc}") from None
    if isinstance(data.get("values"), dict):
        for key in data:
            if key != "values":
                raise FileFormatError(path, lines.get(("", key)), "unknown key beside "
                                      "[values]", key=key)
        table, data = "values", data["values"]
    else:
        table = ""
    values, where = {}, {}
    for key, value in data.items():
        line = lines.get((table, key))
        if key in PARAMETER_NAMES and not _is_number(value):
            raise FileFormatError(path, line, f"value {_short(value)} is not a number",
                                  key=key)
        _keep(path, key, line, value, values, where)
    return values, where, CROWN_DEFAULTS


def _toml_key_lines(text):
    """Best-effort ``{(table, key): line}`` and the first duplicate, if any.

    tomllib reports neither the line of a key nor both lines of a duplicate;
    this scan of simple ``key = value`` lines recovers them for messages.
    """
    lines, table, duplicate = {}, "", None
    for number, raw in enumerate(text.splitlines(), start=1):
        header = re.match(r"\s*\[\s*([A-Za-z0-9_.-]+)\s*\]", raw)
        if header:
            table = header.group(1)
            continue
        entry = re.match(r"\s*([A-Za-z0-9_-]+)\s*=", raw)
        if entry:
            slot = (table, entry.group(1))
            if slot in lines and duplicate is None:
                duplicate = (slot[1], lines[slot], number)
            lines.setdefault(slot, number)
    return lines, duplicate


def _read_yaml(path, text):
    """BicycleParameters' YAML parameter sets (``values:`` layout, or flat)."""
    _check_yaml_events(path, text)
    loader = yaml.SafeLoader(text)
    try:
        root = loader.get_single_node()
        if root is None or not isinstance(root, yaml.MappingNode):
            raise FileFormatError(path, _node_line(root), "expected a mapping of "
                                  "parameter names to values")
        top = _yaml_mapping(path, loader, root)
        if "values" in top:
            for key, (line, node) in top.items():
                if key == "values":
                    continue
                if key not in _YAML_METADATA:
                    expected = ", ".join(_YAML_METADATA)
                    raise FileFormatError(path, line, "unknown key beside 'values'; "
                                          f"expected {expected}", key=key)
                if key == "parameterization":
                    kind = loader.construct_object(node, deep=True)
                    if kind != "benchmark":
                        raise FileFormatError(path, line, f"parameterization {_short(kind)} "
                                              "is not supported; expected 'benchmark'",
                                              key=key)
            line, node = top["values"]
            if not isinstance(node, yaml.MappingNode):
                raise FileFormatError(path, line, "'values' must be a mapping",
                                      key="values")
            top = _yaml_mapping(path, loader, node)
        values, lines, extras = {}, {}, []
        for key, (line, node) in top.items():
            value = _yaml_number(path, loader, key, line, node)
            _keep(path, key, line, value, values, lines, extras)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise FileFormatError(path, mark.line + 1 if mark else None,
                              f"invalid YAML: {problem}") from None
    finally:
        loader.dispose()
    _check_extras(path, values, extras)
    return values, lines, CROWN_DEFAULTS


def _yaml_mapping(path, loader, node):
    """``{key: (line, value node)}``; safe_load would keep duplicates silently."""
    out = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        line = key_node.start_mark.line + 1
        if not isinstance(key, str):
            raise FileFormatError(path, line, f"key {_short(key)} is not a name")
        if key in out:
            raise FileFormatError(path, line, f"duplicate key: first on line "
                                  f"{out[key][0]}, again on line {line}", key=key)
        out[key] = (line, value_node)
    return out


def _yaml_number(path, loader, key, line, node):
    # PyYAML (YAML 1.1) reads an unquoted '1e-3' as a string: accept such plain
    # scalars when they are plain numbers; quoted strings are never numbers.
    value = loader.construct_object(node, deep=True)
    if (isinstance(value, str) and isinstance(node, yaml.ScalarNode)
            and node.style is None and _NUMBER.fullmatch(value)):
        value = float(value)
    if not _is_number(value):
        raise FileFormatError(path, line, f"value {_short(value)} is not a number", key=key)
    return value


def _check_yaml_events(path, text):
    """Refuse aliases and deep nesting before anything is built.

    The event parser is iterative, so this costs one pass over the text and
    no recursion; an alias bomb or a deeply nested list never reaches the
    composer, the constructor or an error message's repr.
    """
    depth = 0
    try:
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, yaml.AliasEvent):
                raise FileFormatError(path, event.start_mark.line + 1, "YAML aliases "
                                      f"(*{event.anchor}) are not accepted in parameter files")
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_YAML_DEPTH:
                    raise FileFormatError(path, event.start_mark.line + 1, "YAML nested "
                                          f"more than {MAX_YAML_DEPTH} levels deep")
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise FileFormatError(path, mark.line + 1 if mark else None,
                              f"invalid YAML: {problem}") from None


def _node_line(node):
    return node.start_mark.line + 1 if node is not None else None


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)
