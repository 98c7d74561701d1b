"""Brake pressure inputs: a measured series from CSV, or a trapezoid profile.

Time 0 of a series is the start of the braking phase. CSV files have a
header naming each column with its unit in brackets, e.g.
``time [s],pressure [bar]`` (``pressure [Pa]`` and ``[kPa]``, ``[MPa]``,
``[psi]`` are accepted too); an optional ``rear pressure [bar]`` column
brakes the rear wheel. Values between samples are interpolated linearly.
"""
from __future__ import annotations

import itertools
import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import FileFormatError, ParameterError
from ..files import file_path, read_unit_csv

#: Highest line pressure accepted [Pa]: 500 bar, several times what bicycle
#: hydraulic brakes reach (the paper's test rider lifts the rear near 80 bar).
MAX_PRESSURE = 500e5
#: Fastest pressure ramp of a trapezoid [Pa/s]: 100 bar in 1 ms.
MAX_RATE = 1e5 * 1e5
#: Shortest time between two samples of a series [s]: half the trapezoid's
#: 1 ns step from the rise to the hold (a shorter interval is a step the
#: integrator restarts across in roundoff).
MIN_INTERVAL = 0.5e-9
#: A trapezoid's hold starts this long after its rise ends [s].
TRAPEZOID_STEP = 1e-9
#: Longest braking phase a series may describe [s].
MAX_DURATION = 600.0
#: Most samples in a series, and the largest pressure file [bytes].
MAX_SAMPLES = 1_000_000
MAX_FILE_BYTES = 64 * 2**20

PRESSURE_UNITS = {"pa": 1.0, "kpa": 1e3, "mpa": 1e6, "bar": 1e5, "mbar": 1e2, "psi": 6894.757}
TIME_UNITS = {"s": 1.0, "ms": 1e-3}


@dataclass(frozen=True)
class PressureSeries:
    """Front (and rear) brake line pressure at times from the start of braking;
    linear between samples.

    Parameters
    ----------
    time : array_like
        Sample times [s] from the start of braking: at least two, from 0 on,
        strictly increasing, at least MIN_INTERVAL apart, at most MAX_DURATION.
    front : array_like
        Front line pressure [Pa] per time, in [0, MAX_PRESSURE].
    rear : array_like, optional
        Rear line pressure [Pa] per time; None brakes the front only.
    name : str, optional
        A label (a file name, the trapezoid).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``pressure``: too few or too many samples, times not finite,
        not increasing, before 0, too close or too long, a pressure missing,
        not finite, negative, above MAX_PRESSURE, or ramping faster than
        MAX_RATE (the message gives the samples).
    """

    time: np.ndarray
    front: np.ndarray
    rear: np.ndarray | None = None
    name: str = ""

    def __post_init__(self):
        t = _floats(self.time, "time")
        if t.ndim != 1 or t.size < 2:
            raise ParameterError("pressure", "a series needs at least two samples")
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ParameterError("pressure", "time must be finite and strictly increasing")
        if t.size > MAX_SAMPLES:
            raise ParameterError("pressure", f"{t.size} samples; at most {MAX_SAMPLES} "
                                 "(inputs.MAX_SAMPLES)")
        if t[0] < 0:
            raise ParameterError("pressure", f"the series starts at {t[0]:g} s; time 0 is the "
                                 "start of braking and a series starts there or later")
        if np.min(np.diff(t)) < MIN_INTERVAL:
            k = int(np.argmin(np.diff(t)))
            raise ParameterError("pressure", f"samples {k} and {k + 1} are {t[k + 1] - t[k]:.3g} s "
                                 f"apart; at least {MIN_INTERVAL:g} s (inputs.MIN_INTERVAL)")
        if t[-1] > MAX_DURATION:
            raise ParameterError("pressure", f"the series ends at {t[-1]:g} s; a braking phase "
                                 f"lasts at most {MAX_DURATION:g} s (inputs.MAX_DURATION)")
        if self.front is None:
            raise ParameterError("pressure", "front pressure must be given, one per time")
        for label, values in (("front", self.front), ("rear", self.rear)):
            if values is None:
                continue
            v = _floats(values, f"{label} pressure")
            if v.shape != t.shape or not np.all(np.isfinite(v)):
                raise ParameterError("pressure", f"{label} pressure must be finite, one per time")
            if np.any(v < 0):
                raise ParameterError("pressure", f"{label} pressure must not be negative")
            if np.any(v > MAX_PRESSURE):
                raise ParameterError("pressure", f"{label} pressure {v.max() / 1e5:g} bar is above "
                                     f"{MAX_PRESSURE / 1e5:g} bar (inputs.MAX_PRESSURE)")
            k = steepest_ramp(t, v)
            if k is not None:
                raise ParameterError("pressure", f"{label} pressure changes "
                                     f"{_ramp(t, v, k) / 1e5:.3g} bar/s between samples {k} and "
                                     f"{k + 1}; at most {MAX_RATE / 1e5:g} bar/s (inputs.MAX_RATE)")

    @property
    def duration(self) -> float:
        """The time of the last sample [s]."""
        return float(self.time[-1])

    def at(self, t):
        """The pressures at a braking time.

        Parameters
        ----------
        t : float
            Time from the start of braking [s].

        Returns
        -------
        front, rear : float
            Line pressures [Pa]; 0 before the series (and rear 0 without a rear
            column), the last values after it.
        """
        if t < self.time[0]:
            return 0.0, 0.0
        front = float(np.interp(t, self.time, self.front))
        rear = 0.0 if self.rear is None else float(np.interp(t, self.time, self.rear))
        return front, rear

    def breakpoints(self):
        """The sample times, where the pressure's slope may jump.

        Returns
        -------
        list of float
            Times [s] (the manoeuvre's integrator restarts across them).
        """
        return [float(x) for x in self.time]


def _floats(values, what):
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError("pressure", f"{what} must be numbers") from None


def _ramp(t, v, k):
    return abs(v[k + 1] - v[k]) / (t[k + 1] - t[k])


def steepest_ramp(t, v):
    """The first interval whose ramp is faster than MAX_RATE.

    The intervals are taken 2 TRAPEZOID_STEP longer: the trapezoid's step from
    the rise to the hold shortens its fall by one (and roundoff).

    Parameters
    ----------
    t : numpy.ndarray
        Times [s], increasing.
    v : numpy.ndarray
        Pressures [Pa] at them.

    Returns
    -------
    int or None
        The index k of the interval t[k]..t[k+1], or None if none is too steep.
    """
    slack = 2 * TRAPEZOID_STEP
    steep = np.nonzero(np.abs(np.diff(v)) > MAX_RATE * (np.diff(t) + slack))[0]
    return int(steep[0]) if steep.size else None


def trapezoid(rate, level, hold, release=None, rear_level=0.0) -> PressureSeries:
    """A trapezoid pressure profile: rise, hold, fall to zero.

    Parameters
    ----------
    rate : float
        Rise rate [Pa/s], > 0 and at most MAX_RATE.
    level : float
        Pressure held [Pa], in [0, MAX_PRESSURE].
    hold : float
        Hold time [s], >= 0.
    release : float, optional
        Fall rate [Pa/s], > 0; default as fast as the rise.
    rear_level : float, optional
        Rear pressure [Pa] held from the start to the end of the fall, in
        [0, MAX_PRESSURE]; 0 brakes the front only.

    Returns
    -------
    PressureSeries

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the argument that is not a finite number, or out of its range
        (a level reached in under 2 ns is named ``level``).
    """
    for name, value in (("rate", rate), ("level", level), ("hold", hold)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real) \
                or not math.isfinite(value):
            raise ParameterError(name, f"must be a finite number, got {value!r}")
    if rate <= 0:
        raise ParameterError("rate", f"pressure rise rate must be positive, got {rate / 1e5:g} bar/s")
    if level < 0:
        raise ParameterError("level", f"pressure must not be negative, got {level / 1e5:g} bar")
    if level > MAX_PRESSURE:
        raise ParameterError("level", f"{level / 1e5:g} bar is above {MAX_PRESSURE / 1e5:g} bar "
                             "(inputs.MAX_PRESSURE)")
    if hold < 0:
        raise ParameterError("hold", f"hold time must not be negative, got {hold}")
    release = rate if release is None else release
    if isinstance(release, bool) or not isinstance(release, numbers.Real) \
            or not (math.isfinite(release) and release > 0):
        raise ParameterError("release", f"release rate must be a positive number [Pa/s], "
                                        f"got {release!r}")
    if isinstance(rear_level, bool) or not isinstance(rear_level, numbers.Real) \
            or not (math.isfinite(rear_level) and 0 <= rear_level <= MAX_PRESSURE):
        raise ParameterError("rear_level", f"must lie in [0, {MAX_PRESSURE / 1e5:g}] bar "
                                           f"(inputs.MAX_PRESSURE), got {rear_level!r}")
    rate, level, hold, release = float(rate), float(level), float(hold), float(release)
    for name, value in (("rate", rate), ("release", release)):
        if value > MAX_RATE:  # a faster ramp is a step the integrator cannot resolve
            raise ParameterError(name, f"{value / 1e5:g} bar/s is above {MAX_RATE / 1e5:g} bar/s "
                                 "(inputs.MAX_RATE)")
    t_rise = level / rate if level > 0 else 1e-3
    t_fall = level / release if level > 0 else 1e-3
    if min(t_rise, t_fall) < 2 * TRAPEZOID_STEP:
        raise ParameterError("level", f"{level / 1e5:g} bar is reached in "
                             f"{min(t_rise, t_fall):.3g} s, shorter than "
                             f"{2 * TRAPEZOID_STEP:g} s: give level 0 or a slower ramp")
    times = [0.0, t_rise, t_rise + hold + TRAPEZOID_STEP, t_rise + hold + t_fall]
    if hold == 0:
        times = [0.0, t_rise, t_rise + t_fall]
        front = [0.0, level, 0.0]
    else:
        front = [0.0, level, level, 0.0]
    rear = None if rear_level == 0 else [0.0] + [rear_level] * (len(times) - 2) + [0.0]
    return PressureSeries(np.array(times), np.array(front, float),
                          None if rear is None else np.array(rear, float),
                          f"trapezoid {rate / 1e5:g} bar/s to {level / 1e5:g} bar, {hold:g} s")


def parse_trapezoid(text: str) -> PressureSeries:
    """A trapezoid from the command line's ``RATE,LEVEL,HOLD[,RELEASE]``
    (bar/s, bar, s, bar/s).

    Parameters
    ----------
    text : str
        E.g. ``"700,100,1"``.

    Returns
    -------
    PressureSeries

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``pressure`` if it is not three or four numbers, else as for
        :func:`trapezoid`.
    """
    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in (3, 4):
        raise ParameterError("pressure", f"trapezoid needs RATE,LEVEL,HOLD[,RELEASE] "
                                         f"(bar/s, bar, s, bar/s), got {text!r}")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ParameterError("pressure", f"trapezoid values must be numbers, got {text!r}") \
            from None
    rate, level, hold = values[0] * 1e5, values[1] * 1e5, values[2]
    release = values[3] * 1e5 if len(values) == 4 else None
    return trapezoid(rate, level, hold, release)


def time_or_pressure_column(key, unit, path, line):
    """What a CSV column of pressure inputs and measurements holds.

    Parameters
    ----------
    key : str
        The column's name, lower case (``time``, ``pressure``, ``front
        pressure``, ``rear pressure`` ...).
    unit : str
        Its unit, as in the header's brackets (:data:`TIME_UNITS`,
        :data:`PRESSURE_UNITS`).
    path : str or os.PathLike
        The file, for messages.
    line : int
        The header's line, for messages.

    Returns
    -------
    tuple or None
        (``"time"``, ``"front"`` or ``"rear"``; factor to SI), or None for a
        column of another name.

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file and line, for an unknown time or pressure unit.
    """
    unit_key = unit.strip().lower()
    if key == "time":
        if unit_key not in TIME_UNITS:
            raise FileFormatError(path, line, f"unknown time unit [{unit}]; use "
                                  f"{', '.join(TIME_UNITS)}")
        return "time", TIME_UNITS[unit_key]
    if key in ("pressure", "front pressure", "pressure front", "rear pressure",
               "pressure rear"):
        if unit_key not in PRESSURE_UNITS:
            raise FileFormatError(path, line, f"unknown pressure unit [{unit}]; use "
                                  f"{', '.join(PRESSURE_UNITS)}")
        return ("rear" if "rear" in key else "front"), PRESSURE_UNITS[unit_key]
    return None


def _column(name, unit, path, line):
    found = time_or_pressure_column(name.strip().lower(), unit, path, line)
    if found is None:
        raise FileFormatError(path, line, f"unknown column {name.strip()!r}; expected "
                              "'time [s]', 'pressure [bar]' and optionally 'rear pressure [bar]'")
    return found


def read_pressure_csv(path) -> PressureSeries:
    """A pressure series from a CSV file (see the module docstring); time 0 is
    its first row.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    PressureSeries
        Named after the file.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``path`` if it is not a file name.
    ~bikemodels.errors.FileFormatError
        Naming the file and line: unreadable, too large, an unknown column or
        unit, a value that is not a finite number, fewer than two rows, time
        not increasing, a negative pressure or a ramp faster than MAX_RATE.
    """
    path = file_path(path)
    data, lines = read_unit_csv(
        path, MAX_FILE_BYTES, "inputs.MAX_FILE_BYTES",
        lambda name, unit, line: _column(name, unit, path, line),
        {"time": "time [s]", "front": "pressure [bar]"},
        "e.g. 'time [s]' or 'pressure [bar]'")
    return series_from_columns(path, data, lines)


def series_from_columns(path, data, lines) -> PressureSeries:
    """The pressure series of columns read by
    :func:`~bikemodels.files.read_unit_csv`, its rows checked as a pressure
    file's are (also the pressure of a measurement).

    Parameters
    ----------
    path : str or os.PathLike
        The file, for messages.
    data : dict
        Columns in SI: ``time`` [s], ``front`` [Pa], optionally ``rear`` [Pa].
    lines : list of int
        Each row's file line.

    Returns
    -------
    PressureSeries
        Shifted so the first row is time 0.

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file and line: fewer than two rows, time not increasing, a
        negative pressure or a ramp faster than MAX_RATE.
    """
    t = data["time"]
    if t.size < 2:
        raise FileFormatError(path, None, "needs at least two rows of data")
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if bad.size:
        raise FileFormatError(path, lines[bad[0] + 1], "time is not strictly increasing")
    for kind in ("front", "rear"):
        if kind in data and np.any(data[kind] < 0):
            raise FileFormatError(path, lines[int(np.nonzero(data[kind] < 0)[0][0])],
                                  "negative pressure")
        k = steepest_ramp(t, data[kind]) if kind in data else None
        if k is not None:
            raise FileFormatError(path, lines[k + 1], f"pressure changes "
                                  f"{_ramp(t, data[kind], k) / 1e5:.3g} bar/s from the row "
                                  f"before; at most {MAX_RATE / 1e5:g} bar/s (inputs.MAX_RATE)")
    # time 0 is the first row (the start of braking); the shifted times carry
    # roundoff (0.4 - 0.3 = 0.10000000000000003), which the manoeuvre's plan
    # absorbs (manoeuvre.TIME_SNAP)
    return PressureSeries(t - t[0], data["front"], data.get("rear"), path.name)


#: Most single inputs one ``SPEC[;SPEC...]`` may expand to (a study's
#: runs are bounded again by study.MAX_RUNS).
MAX_EXPANDED = 1_000_000


def expand_pressure_specs(text: str) -> list[str]:
    """The single --pressure specs of a study's ``SPEC[;SPEC...]``.

    Each SPEC is a CSV path or a trapezoid whose fields (RATE, LEVEL, HOLD,
    RELEASE) may each be a range ``LO..HI/N``: N values from LO to HI, ends
    included, so ``trapezoid:300..1500/13,100,1.0`` is the 13 trapezoids
    ``trapezoid:300,100,1.0`` ... ``trapezoid:1500,100,1.0`` (ranges in
    several fields give every combination, the first field varying
    slowest). Each spec returned is one ``pressure_input`` reads (the
    numbers written so that they read back exactly); ranges are checked
    here, the trapezoids themselves by ``pressure_input``.

    Parameters
    ----------
    text : str
        ``SPEC[;SPEC...]``; rates in bar/s, levels in bar, times in s, as for
        ``--pressure``.

    Returns
    -------
    list of str
        One plain spec per pressure input, in order.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``pressure``: an empty spec, a malformed range.
    """
    if not isinstance(text, str):
        raise ParameterError("pressure", f"must be a string, got {text!r}")
    specs = [part.strip() for part in text.split(";")]
    if not any(specs):
        raise ParameterError("pressure", "no pressure input given")
    out = []
    for spec in specs:
        if not spec:
            raise ParameterError("pressure", f"empty SPEC between ';' in {text!r}")
        if not spec.startswith("trapezoid:"):
            out.append(spec)
            continue
        fields = [f.strip() for f in spec[len("trapezoid:"):].split(",")]
        values = [_range_values(f, spec) for f in fields]
        count = math.prod(len(v) for v in values)
        if len(out) + count > MAX_EXPANDED:
            raise ParameterError("pressure", f"{text!r} gives more than {MAX_EXPANDED:,} inputs "
                                 "(inputs.MAX_EXPANDED)")
        for combination in itertools.product(*values):
            out.append("trapezoid:" + ",".join(combination))
    return out


def _range_values(field: str, spec: str) -> list[str]:
    """``LO..HI/N`` as N numbers written to read back exactly; any other field as given."""
    if ".." not in field:
        return [field]
    ends, _, count = field.partition("/")
    lo, _, hi = ends.partition("..")
    try:
        lo, hi, n = float(lo), float(hi), int(count)
    except ValueError:
        raise ParameterError("pressure", f"range {field!r} in {spec!r} must be LO..HI/N "
                             "(numbers LO, HI and a whole number N)") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or n < 1 or n > MAX_EXPANDED \
            or (n == 1 and lo != hi) or lo > hi:
        raise ParameterError("pressure", f"range {field!r} in {spec!r}: need finite LO <= HI "
                             f"and N from 2 to {MAX_EXPANDED:,} (or N = 1 with LO = HI)")
    return [_exact(x) for x in np.linspace(lo, hi, n)]


def _exact(x) -> str:
    """The shortest text that reads back as the float ``x`` (300.0 -> '300')."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def pressure_input(spec: str) -> PressureSeries:
    """The command line's ``--pressure``.

    Parameters
    ----------
    spec : str
        ``trapezoid:RATE,LEVEL,HOLD[,RELEASE]`` (bar/s, bar, s, bar/s) or the
        path of a CSV file.

    Returns
    -------
    PressureSeries

    Raises
    ------
    ~bikemodels.errors.ParameterError
        If ``spec`` is not a string, or a trapezoid is not valid.
    ~bikemodels.errors.FileFormatError
        For a CSV file that cannot be read (see :func:`read_pressure_csv`).
    """
    if not isinstance(spec, str):
        raise ParameterError("pressure", f"must be a string, got {spec!r}")
    if spec.startswith("trapezoid:"):
        return parse_trapezoid(spec[len("trapezoid:"):])
    return read_pressure_csv(spec)
