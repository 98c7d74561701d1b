"""Road height profiles z(x) for the braking model (bumps, the paper's RDF idea).

x runs along the road (forward; the rear hub starts the manoeuvre at
x = 0), z is the height above the road plane (normal to the gradient); both
in metres. The native layer interpolates the profile by cubic Hermite pieces
(value and slope continuous, so the tyre forces are too) and holds it flat
at the end heights outside the table. Each tyre reads the height and slope
under its hub: a radial point follower, deflection = R0 - (hub height above
the road beneath it), the normal force along the profile's normal. That is
good for features long against the tyre's contact (a few cm) and slopes up
to MAX_SLOPE: a steeper face would touch the tyre ahead of the point under
the hub (the gap error R0 (sqrt(1 + s^2) - 1) is 7 mm at s = 0.2), and the
tyre's envelope over short obstacles is not modelled.

    >>> from bikemodels.braking import BrakingModel, bump
    >>> model = BrakingModel.for_rider("test_rider", road=bump(0.03, 2.0, 3.0))

CSV files: a header ``x [m],z [m]`` (``[mm]`` accepted for either column),
one point per row, x strictly increasing, ``#`` comment lines.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import FileFormatError, ParameterError
from ..files import file_path, read_unit_csv

#: Steepest road slope dz/dx the point-follower contact accepts (11.3 deg).
MAX_SLOPE = 0.2
#: Largest |height| of a profile [m].
MAX_HEIGHT = 2.0
#: Farthest point of a profile from x = 0 [m]: ten times the longest run
#: (20 m/s for inputs.MAX_DURATION); the knots keep their spacing in roundoff.
MAX_EXTENT = 1.2e5
#: Most points in a profile, and the largest profile file [bytes].
MAX_POINTS = 100_000
MAX_FILE_BYTES = 16 * 2**20
#: Points sampled per cosine bump (exact slopes: the Hermite error is ~1e-7 of its height).
BUMP_POINTS = 65

LENGTH_UNITS = {"m": 1.0, "mm": 1e-3}


def hermite(x, z, slope, s):
    """The profile at ``s`` as the native layer evaluates it (cubic Hermite pieces,
    flat at the end heights outside the table).

    Parameters
    ----------
    x : numpy.ndarray
        Knots along the road [m], strictly increasing.
    z : numpy.ndarray
        Heights at the knots [m].
    slope : numpy.ndarray
        Slopes dz/dx at the knots.
    s : float or array_like
        Where along the road [m].

    Returns
    -------
    height : numpy.ndarray
        z(s) [m].
    slope : numpy.ndarray
        dz/dx at s (dimensionless), 0 outside the table.
    """
    s = np.asarray(s, dtype=float)
    k = np.clip(np.searchsorted(x, s, side="right") - 1, 0, len(x) - 2) if len(x) > 1 else 0
    if len(x) == 1:
        return np.full_like(s, z[0]), np.zeros_like(s)
    h = x[k + 1] - x[k]
    a = np.clip((s - x[k]) / h, 0.0, 1.0)
    b = 1.0 - a
    d0, d1 = slope[k] * h, slope[k + 1] * h
    f = b * b * ((1 + 2 * a) * z[k] + a * d0) + a * a * ((1 + 2 * b) * z[k + 1] - b * d1)
    df = (6 * a * b * (z[k + 1] - z[k]) + b * (b - 2 * a) * d0 + a * (a - 2 * b) * d1) / h
    outside = (s <= x[0]) | (s >= x[-1])
    return f, np.where(outside, 0.0, df)


def _pchip_slopes(x, z):
    """Fritsch-Carlson (PCHIP) slopes, 0 at both ends: the slope is continuous
    into the flat road outside, and no overshoot between points."""
    from scipy.interpolate import PchipInterpolator

    if len(x) < 3:
        return np.zeros_like(z)
    slope = PchipInterpolator(x, z).derivative()(x)
    slope[0] = slope[-1] = 0.0
    return slope


def _steepest(x, z, slope):
    """(largest |dz/dx| of the interpolant, index of the knot before it)."""
    if len(x) < 2:
        return 0.0, 0
    a = np.linspace(0.0, 1.0, 9)
    s = x[:-1, None] + a[None, :] * np.diff(x)[:, None]
    _, df = hermite(x, z, slope, s.ravel())
    per_piece = np.max(np.abs(df.reshape(s.shape)), axis=1)
    k = int(np.argmax(per_piece))
    return float(per_piece[k]), k


@dataclass(frozen=True)
class RoadProfile:
    """A road height profile: heights z at points x along the road, with slopes.

    Parameters
    ----------
    x : array_like
        Points along the road [m], strictly increasing, within +-MAX_EXTENT.
    z : array_like
        Heights above the road plane [m], within +-MAX_HEIGHT.
    slope : array_like
        dz/dx at the points; the interpolant may nowhere be steeper than
        MAX_SLOPE.
    name : str, optional
        A label (a file name, the bump).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``road``: arrays of different lengths, more than MAX_POINTS
        points, a value not finite, x not increasing or too far, a height or a
        slope beyond its limit (the message gives where).
    """

    x: np.ndarray
    z: np.ndarray
    slope: np.ndarray
    name: str = ""

    def __post_init__(self):
        x, z, s = (np.asarray(a, dtype=float) for a in (self.x, self.z, self.slope))
        if x.ndim != 1 or x.size < 1 or z.shape != x.shape or s.shape != x.shape:
            raise ParameterError("road", "x, z and slope must be 1-D, one value per point")
        if x.size > MAX_POINTS:
            raise ParameterError("road", f"{x.size} points; at most {MAX_POINTS} "
                                 "(road.MAX_POINTS)")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z)) and np.all(np.isfinite(s))):
            raise ParameterError("road", "x, z and slope must be finite (no NaN)")
        if np.max(np.abs(x)) > MAX_EXTENT:
            raise ParameterError("road", f"x = {x[np.argmax(np.abs(x))]:g} m is farther than "
                                 f"{MAX_EXTENT:g} m from the start (road.MAX_EXTENT)")
        bad = np.nonzero(np.diff(x) <= 0)[0]
        if bad.size:
            raise ParameterError("road", f"x must be strictly increasing (point {bad[0] + 1}: "
                                 f"{x[bad[0] + 1]:g} m after {x[bad[0]]:g} m)")
        if np.max(np.abs(z)) > MAX_HEIGHT:
            raise ParameterError("road", f"height {np.max(np.abs(z)):g} m is beyond "
                                 f"{MAX_HEIGHT:g} m (road.MAX_HEIGHT)")
        steepest, k = _steepest(x, z, s)
        if steepest > MAX_SLOPE:
            raise ParameterError("road", f"slope {steepest:.3g} between x = {x[k]:g} m and "
                                 f"{x[k + 1]:g} m is steeper than {MAX_SLOPE:g} (road.MAX_SLOPE,"
                                 " the limit of the point-follower tyre contact)")
        for key, value in (("x", x), ("z", z), ("slope", s)):
            value.flags.writeable = False
            object.__setattr__(self, key, value)

    @classmethod
    def from_points(cls, x, z, name="points") -> "RoadProfile":
        """A profile through points, with monotone (PCHIP) slopes, 0 at both ends.

        Parameters
        ----------
        x : array_like
            Points along the road [m], strictly increasing, at least two.
        z : array_like
            Heights [m], one per point.
        name : str, optional
            A label.

        Returns
        -------
        RoadProfile

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``road``, as for :class:`RoadProfile`.
        """
        x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
        if x.ndim != 1 or z.shape != x.shape or x.size < 2:
            raise ParameterError("road", "needs at least two points, one z per x")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
            raise ParameterError("road", "x and z must be finite (no NaN)")
        if np.any(np.diff(x) <= 0):
            return cls(x, z, np.zeros_like(z), name)  # the check names the point
        return cls(x, z, _pchip_slopes(x, z), name)

    def at(self, s):
        """The height and slope under a point of the road.

        Parameters
        ----------
        s : float or array_like
            Where along the road [m].

        Returns
        -------
        height : numpy.ndarray
            z [m].
        slope : numpy.ndarray
            dz/dx (dimensionless).
        """
        return hermite(self.x, self.z, self.slope, s)

    def table(self):
        """What the native lookups interpolate.

        Returns
        -------
        x, z, slope : numpy.ndarray
            Knots [m], heights [m] and slopes (read-only arrays).
        """
        return self.x, self.z, self.slope


def bump(height, length, position) -> RoadProfile:
    """A cosine bump, z = height (1 - cos(2 pi (x - position) / length)) / 2 from
    ``position`` to ``position + length``.

    Value and slope are continuous; the steepest slope is pi height / length.

    Parameters
    ----------
    height : float
        Peak height [m]; negative for a dip.
    length : float
        Length along the road [m], > 0.
    position : float
        Where it starts [m] (the rear hub starts at x = 0).

    Returns
    -------
    RoadProfile

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the argument that is not a finite number, a length that is not
        positive, a bump beyond MAX_EXTENT or MAX_HEIGHT, or ``length`` when the
        bump would be steeper than MAX_SLOPE (the message gives the shortest
        allowed length).
    """
    for key, value in (("height", height), ("length", length), ("position", position)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real) \
                or not math.isfinite(value):
            raise ParameterError(key, f"must be a finite number of metres, got {value!r}")
    if length <= 0:
        raise ParameterError("length", f"bump length must be positive, got {length} m")
    for key, value in (("position", position), ("length", position + length)):
        if abs(value) > MAX_EXTENT:
            raise ParameterError(key, f"the bump reaches {value:g} m, farther than "
                                      f"{MAX_EXTENT:g} m from the start (road.MAX_EXTENT)")
    if abs(height) > MAX_HEIGHT:
        raise ParameterError("height", f"{height} m is beyond {MAX_HEIGHT:g} m (road.MAX_HEIGHT)")
    if math.pi * abs(height) / length > MAX_SLOPE:
        raise ParameterError("length", f"a {height} m bump {length} m long has slope "
                             f"{math.pi * abs(height) / length:.3g}, steeper than {MAX_SLOPE:g} "
                             f"(road.MAX_SLOPE): make it at least "
                             f"{math.pi * abs(height) / MAX_SLOPE:.3g} m long")
    phase = np.linspace(0.0, 2 * math.pi, BUMP_POINTS)
    x = position + length * phase / (2 * math.pi)
    z = height * (1 - np.cos(phase)) / 2
    slope = height * math.pi / length * np.sin(phase)
    slope[0] = slope[-1] = 0.0  # sin(2 pi) is not exactly 0
    return RoadProfile(x, z, slope, f"bump {height:g} m, {length:g} m long at {position:g} m")


def parse_bump(text: str) -> RoadProfile:
    """A bump from the command line's ``HEIGHT,LENGTH,POSITION`` (metres).

    Parameters
    ----------
    text : str
        E.g. ``"0.03,2,3"``.

    Returns
    -------
    RoadProfile

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``road`` if it is not three numbers, else as for :func:`bump`.
    """
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 3:
        raise ParameterError("road", f"bump needs HEIGHT,LENGTH,POSITION (m), got {text!r}")
    try:
        height, length, position = (float(p) for p in parts)
    except ValueError:
        raise ParameterError("road", f"bump values must be numbers, got {text!r}") from None
    return bump(height, length, position)


def _column(name, unit, path, line):
    key, unit_key = name.strip().lower(), unit.strip().lower()
    if key not in ("x", "z"):
        raise FileFormatError(path, line, f"unknown column {name.strip()!r}; expected "
                              "'x [m]' and 'z [m]'")
    if unit_key not in LENGTH_UNITS:
        raise FileFormatError(path, line, f"unknown unit [{unit}] of {key}; use "
                              f"{', '.join(LENGTH_UNITS)}")
    return key, LENGTH_UNITS[unit_key]


def read_road_csv(path) -> RoadProfile:
    """A profile from a CSV file: header ``x [m],z [m]`` (``[mm]`` accepted), one
    point per row, x strictly increasing, ``#`` comment lines.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    RoadProfile
        Named after the file.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``path`` if it is not a file name.
    ~bikemodels.errors.FileFormatError
        Naming the file and line: unreadable, too large, a bad header, a value
        that is not a finite number, fewer than two points, x not increasing,
        or a profile beyond the limits (the steepest piece's line).
    """
    path = file_path(path)
    data, lines = read_unit_csv(
        path, MAX_FILE_BYTES, "road.MAX_FILE_BYTES",
        lambda name, unit, line: _column(name, unit, path, line),
        {"x": "'x [m]'", "z": "'z [m]'"}, "e.g. 'x [m]' and 'z [m]'",
        MAX_POINTS, "road.MAX_POINTS")
    x, z = data["x"], data["z"]
    if x.size < 2:
        raise FileFormatError(path, None, "needs at least two points")
    bad = np.nonzero(np.diff(x) <= 0)[0]
    if bad.size:
        raise FileFormatError(path, lines[bad[0] + 1], "x is not strictly increasing")
    try:
        return RoadProfile.from_points(x, z, path.name)
    except ParameterError as exc:
        steepest, k = _steepest(x, z, _pchip_slopes(x, z))
        where = lines[k + 1] if steepest > MAX_SLOPE else None
        raise FileFormatError(path, where, str(exc).removeprefix("parameter 'road': ")) \
            from None


def road_input(spec: str) -> RoadProfile:
    """The command line's ``--road``.

    Parameters
    ----------
    spec : str
        ``bump:HEIGHT,LENGTH,POSITION`` (metres) or the path of a CSV file.

    Returns
    -------
    RoadProfile

    Raises
    ------
    ~bikemodels.errors.ParameterError
        If ``spec`` is not a string, or a bump is not valid.
    ~bikemodels.errors.FileFormatError
        For a CSV file that cannot be read (see :func:`read_road_csv`).
    """
    if not isinstance(spec, str):
        raise ParameterError("road", f"must be a string, got {spec!r}")
    if spec.startswith("bump:"):
        return parse_bump(spec[len("bump:"):])
    return read_road_csv(spec)
