"""A measured braking run: the brake pressure that drove it and what was recorded.

A measurement CSV is read by the same reader as pressure inputs
(files.read_unit_csv): a header naming each column with its unit, time 0 =
the first row = the start of braking. Columns:

    time [s|ms], pressure [bar|Pa|kPa|MPa|mbar|psi], rear pressure [...] (optional)
    vehicle speed [m/s|km/h], front wheel speed [...], rear wheel speed [...],
    pitch rate [rad/s|deg/s] (positive nose down), fork travel [m|mm],
    imu fx [m/s^2|g], imu fz [m/s^2|g], imu pitch rate [rad/s|deg/s],
    front pulse speed [m/s|km/h], rear pulse speed [m/s|km/h]

and at least one of the measured signals. Wheel speeds are circumferential
(omega R0). The imu and pulse columns are the instruments' readings, named
and defined as in bikemodels.braking.sensors: the IMU's specific force in
frame axes at the data-acquisition box (at rest on a level road imu fz reads
+g) and its gyro, the speeds a controller derives from the pulse wheels
(fitted against the model's readings with the calibration's SensorSpec:
give the test bike's teeth and time-out). A column name may also be the
signal's own name (``imu_fx [m/s^2]``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import FileFormatError, ParameterError
from ..files import file_path, read_unit_csv
from .inputs import MAX_FILE_BYTES, PressureSeries, series_from_columns, time_or_pressure_column

_SPEED = {"m/s": 1.0, "km/h": 1 / 3.6}
_RATE = {"rad/s": 1.0, "deg/s": math.pi / 180}
_FORCE = {"m/s^2": 1.0, "m/s2": 1.0, "g": 9.80665}  # specific force; g standard (ISO 80000-3)
#: The signals a measurement may hold (the model's signal columns), their
#: header names and units (unit name -> scale to SI).
SIGNALS = {
    "vehicle_speed": (("vehicle speed", "speed"), _SPEED),
    "front_wheel_speed": (("front wheel speed",), _SPEED),
    "rear_wheel_speed": (("rear wheel speed",), _SPEED),
    "pitch_rate": (("pitch rate",), _RATE),
    "fork_deflection": (("fork travel", "fork deflection"), {"m": 1.0, "mm": 1e-3}),
    # the instruments' readings (bikemodels.braking.sensors)
    "imu_fx": (("imu fx",), _FORCE),
    "imu_fz": (("imu fz",), _FORCE),
    "imu_pitch_rate": (("imu pitch rate",), _RATE),
    "front_pulse_speed": (("front pulse speed",), _SPEED),
    "rear_pulse_speed": (("rear pulse speed",), _SPEED),
}
#: Columns that name an acceleration the model does not read as such.
_ASK_FOR_IMU = ("acceleration", "specific force", "accel")


@dataclass(frozen=True)
class Measurement:
    """A measured run: the signals recorded at times from the start of
    braking, and the pressure series that drove it.

    Parameters
    ----------
    time : numpy.ndarray
        Sample times [s] from the start of braking, finite and strictly
        increasing, two or more.
    pressure : ~bikemodels.braking.inputs.PressureSeries
        The brake pressure that drove the run (its time 0 the start of
        braking).
    signals : dict
        Signal name (a key of :data:`SIGNALS`: ``vehicle_speed``,
        ``imu_fx`` ...) -> values at ``time`` (SI units: m/s, rad/s, m,
        m/s^2), finite; one signal or more.
    name : str, optional
        Where it came from (the CSV file's name).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``measurement``: time not increasing or not finite, no
        signal, an unknown signal, or one not finite or of another length.
    """

    time: np.ndarray
    pressure: PressureSeries
    signals: dict = field(default_factory=dict)
    name: str = ""

    def __post_init__(self):
        t = np.asarray(self.time, dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ParameterError("measurement", "time must be finite and strictly increasing, "
                                                "two samples or more")
        if not isinstance(self.pressure, PressureSeries):
            raise ParameterError("measurement", "pressure must be a PressureSeries")
        if not self.signals:
            raise ParameterError("measurement", f"no measured signal; give one or more of "
                                                f"{', '.join(SIGNALS)}")
        for name, values in self.signals.items():
            if name not in SIGNALS:
                raise ParameterError("measurement", f"unknown signal {name!r}; known: "
                                                    f"{', '.join(SIGNALS)}")
            v = np.asarray(values, dtype=float)
            if v.shape != t.shape or not np.all(np.isfinite(v)):
                raise ParameterError("measurement", f"{name} must be finite, one per time")


def _column(name, unit, path, line):
    key = " ".join(name.replace("_", " ").strip().lower().split())
    found = time_or_pressure_column(key, unit, path, line)
    if found is not None:
        return found
    unit_key = unit.strip().lower()
    for signal, (names, units) in SIGNALS.items():
        if key in names:
            if unit_key not in units:
                raise FileFormatError(path, line, f"unknown {names[0]} unit [{unit}]; use "
                                      f"{', '.join(units)}")
            return signal, units[unit_key]
    if any(word in key for word in _ASK_FOR_IMU):
        raise FileFormatError(path, line, f"column {name.strip()!r}: give the IMU's specific "
                              "force in frame axes as 'imu fx [m/s^2]' and 'imu fz [m/s^2]'")
    raise FileFormatError(path, line, f"unknown column {name.strip()!r}; expected 'time [s]', "
                          "'pressure [bar]', optionally 'rear pressure [bar]', and any of "
                          + ", ".join(f"'{names[0]} [{next(iter(SIGNALS[s][1]))}]'"
                                      for s, (names, _) in SIGNALS.items()))


def read_measurement_csv(path) -> Measurement:
    """A measurement from a unit-tagged CSV file (the module docstring lists
    the columns and their units), converted to SI units.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file: a header naming each column with its unit, time 0 the
        first row (the start of braking).

    Returns
    -------
    Measurement

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file and line: a missing time or pressure column, an
        unknown column or unit, no measured signal, a value that is not
        finite, time not strictly increasing, a file too large.
    """
    path = file_path(path)
    data, lines = read_unit_csv(
        path, MAX_FILE_BYTES, "inputs.MAX_FILE_BYTES",
        lambda name, unit, line: _column(name, unit, path, line),
        {"time": "time [s]", "front": "pressure [bar]"},
        "e.g. 'time [s]', 'pressure [bar]' or 'vehicle speed [km/h]'")
    signals = {key: values for key, values in data.items() if key in SIGNALS}
    if not signals:
        raise FileFormatError(path, None, "no measured signal; give one or more of "
                              + ", ".join(f"'{SIGNALS[s][0][0]}'" for s in SIGNALS))
    series = series_from_columns(path, data, lines)
    return Measurement(series.time, series, signals, path.name)
