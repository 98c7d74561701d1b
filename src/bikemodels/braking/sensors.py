"""The instruments of a test bike, as a controller reads them, from a run's rows.

One module for every interface (``braking.run``'s signals, the fixed-step
plant, the CLI): :class:`SensorSpec` holds the settings, :func:`sensor_readings`
turns rows into readings, and :class:`Instruments` does the same row block by
row block, carrying what the instruments remember (pulse times, held samples,
the noise generator) from one block to the next, so that a plant stepped row
by row reads what one call on all its rows reads.

Axes and signs (ISO 8855 vehicle axes, in the plane of the bike): frame x
forward, frame z up, both fixed in the frame (pitch 0: x along the road);
pitch positive nose down. The road frame's gravity is g (-sin slope,
-cos slope) (codegen/braking_ebike.py; slope > 0 uphill).

- IMU at the data-acquisition box (parameters ``das_x``, ``das_z``), axes
  the frame's: ``imu_fx``, ``imu_fz`` the specific force f = a - g_vec (what an
  accelerometer reports: at rest it reads +g along the true vertical, i.e.
  g (-sin pitch, cos pitch) on a level road, g (sin(slope - pitch),
  cos(slope - pitch)) on the slope), and ``imu_pitch_rate`` the gyro about
  the frame's lateral axis, positive nose down (the frame's pitch rate).
  ``sensor_acceleration`` stays the kinematic acceleration a along frame x.
- Wheel-speed sensors: a pulse wheel of ``teeth`` teeth on each wheel and a
  pickup fixed to the frame (rear: the dropout; front: the fork's lower leg,
  which slides along the steer axis but does not turn against the frame),
  so a pulse is the wheel turning one tooth *relative to the frame*
  (theta_R, theta_F), in either direction (a passive pickup cannot tell).
  ``*_wheel_pulses``: pulses counted from the first row. ``*_pulse_speed``:
  the speed a controller derives, (2 pi / teeth) R0 / (time between the last
  two pulses) [m/s, like the wheel-speed signals], pulse times captured by a
  timer of ``timer_resolution``; between pulses the last value is held, and
  it reads 0 once no pulse has come for ``speed_timeout``. It is the mean
  speed over the last tooth, relative to the frame: it differs from
  ``*_wheel_speed`` ((pitch rate + wheel rate) R0) by the pitch rate times R0.
  Pulse times are interpolated linearly in the wheel angle between rows.
  Before the first row the wheel is taken as turning steadily at its first
  row's rate (a run starts rolling steadily), so the first row already reads.
- Brake line pressure sensors: ``*_pressure_sensor``, the line pressure
  clipped to ``pressure_range`` and quantised to ``pressure_resolution``.
- Optional (off by default): a sample-and-hold at ``sample_rate`` (instants
  k / sample_rate from the start of braking; each row reads the last sample,
  the analog channels interpolated linearly between rows at the instant),
  and seeded Gaussian noise on the analog channels (IMU, pressures: added
  before the pressure's clipping and quantisation), one draw per channel
  per sample in the order imu_fx, imu_fz, imu_pitch_rate, front and rear
  pressure, from xoshiro256** seeded by splitmix64 from ``seed`` (Marsaglia's
  polar method).

The instruments are computed in C (``_native/bm_sensors.c``, through
``bikemodels._native.sensors``), row by row: the FMU of the plant compiles
the same C, so every interface reads the same, noise included.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields

import numpy as np

from .._native import sensors as _native
from ..errors import FileFormatError, ParameterError
from ..files import file_path, read_toml

#: Teeth per revolution: 36 (10 degrees a tooth), the order of an ABS pulse
#: ring on a small wheel or of the holes of a bicycle brake rotor read as a
#: pulse disc. On the 0.35 m wheel at 20 km/h that is ~90 pulses/s, a new
#: value every ~11 ms, and with the 0.1 s time-out a floor of ~0.6 m/s.
DEFAULT_TEETH = 36
#: No pulse for this long: the speed reads 0 [s].
DEFAULT_SPEED_TIMEOUT = 0.1
#: Pulse capture timer tick [s]: a 1 MHz timer.
DEFAULT_TIMER_RESOLUTION = 1e-6
#: A 0-250 bar transducer (the paper's rider lifts the rear near 80 bar;
#: the plant accepts up to 500 bar) read by a 12-bit converter: 6.1 kPa.
DEFAULT_PRESSURE_RANGE = (0.0, 250e5)
DEFAULT_PRESSURE_RESOLUTION = 250e5 / 4096
MAX_TEETH = 10_000
MAX_SAMPLE_RATE = 1e6  # Hz

#: Reading columns, units and descriptions (added to signals.UNITS / DESCRIPTIONS).
UNITS = {
    "imu_fx": "m/s^2", "imu_fz": "m/s^2", "imu_pitch_rate": "rad/s",
    "front_wheel_pulses": "-", "rear_wheel_pulses": "-",
    "front_pulse_speed": "m/s", "rear_pulse_speed": "m/s",
    "front_pressure_sensor": "Pa", "rear_pressure_sensor": "Pa",
}
DESCRIPTIONS = {
    "imu_fx": "IMU at the data-acquisition box: specific force (acceleration minus gravity) "
              "along frame x, forward (an accelerometer's reading)",
    "imu_fz": "IMU at the data-acquisition box: specific force along frame z, up "
              "(+g at rest on a level road, pitch 0)",
    "imu_pitch_rate": "IMU gyro: frame pitch rate, positive nose down",
    "front_wheel_pulses": "front wheel-speed sensor pulses since the first row (one per tooth "
                          "of the wheel relative to the frame)",
    "rear_wheel_pulses": "rear wheel-speed sensor pulses since the first row",
    "front_pulse_speed": "front wheel speed from the time between the last two pulses, times "
                         "R0 (held between pulses, 0 after the time-out)",
    "rear_pulse_speed": "rear wheel speed from the time between the last two pulses, times R0",
    "front_pressure_sensor": "front brake line pressure as its transducer reads it (range, "
                             "resolution)",
    "rear_pressure_sensor": "rear brake line pressure as its transducer reads it",
}
#: The settings (SensorSpec's fields; the range's two ends apart): unit, description.
SETTINGS = {
    "teeth": ("-", "pulse wheel teeth per revolution (wheel-speed sensors)"),
    "speed_timeout": ("s", "no pulse for this long: the pulse-timed speed reads 0"),
    "timer_resolution": ("s", "tick of the timer that captures the pulse times"),
    "pressure_low": ("Pa", "pressure sensors' range, low end (readings clipped to it)"),
    "pressure_high": ("Pa", "pressure sensors' range, high end"),
    "pressure_resolution": ("Pa", "pressure sensors' resolution (one code)"),
    "sample_rate": ("Hz", "sample-and-hold rate, samples at k / sample_rate (0: none, every "
                          "step reads)"),
    "accel_noise": ("m/s^2", "standard deviation of the Gaussian noise on imu_fx, imu_fz "
                             "(0: none)"),
    "gyro_noise": ("rad/s", "standard deviation of the noise on imu_pitch_rate (0: none)"),
    "pressure_noise": ("Pa", "standard deviation of the noise on the pressure sensors, added "
                             "before their range and resolution (0: none)"),
    "seed": ("-", "seed of the noise generator (xoshiro256** seeded by splitmix64)"),
}
#: Seeds the noise generator takes (it is seeded with 64 bits).
MAX_SEED = 2**64 - 1


@dataclass(frozen=True)
class SensorSpec:
    """The instruments' settings; the defaults are documented in the module."""

    teeth: int = DEFAULT_TEETH  # pulse wheel teeth per revolution
    speed_timeout: float = DEFAULT_SPEED_TIMEOUT  # s without a pulse: speed 0
    timer_resolution: float = DEFAULT_TIMER_RESOLUTION  # s, pulse capture tick
    pressure_range: tuple = DEFAULT_PRESSURE_RANGE  # Pa (low, high)
    pressure_resolution: float = DEFAULT_PRESSURE_RESOLUTION  # Pa
    sample_rate: float | None = None  # Hz of the sample-and-hold; None: every row
    accel_noise: float = 0.0  # m/s^2, standard deviation on imu_fx, imu_fz
    gyro_noise: float = 0.0  # rad/s, on imu_pitch_rate
    pressure_noise: float = 0.0  # Pa, on the pressure sensors
    seed: int = 0  # of the noise generator

    def __post_init__(self):
        if isinstance(self.teeth, bool) or not isinstance(self.teeth, numbers.Integral) \
                or not 1 <= self.teeth <= MAX_TEETH:
            raise ParameterError("teeth", f"must be an integer from 1 to {MAX_TEETH}, "
                                          f"got {self.teeth!r}")
        _positive("speed_timeout", self.speed_timeout)
        _positive("timer_resolution", self.timer_resolution)
        try:
            low, high = (float(v) for v in self.pressure_range)
        except (TypeError, ValueError):
            raise ParameterError("pressure_range", f"must be (low, high) in Pa, got "
                                                   f"{self.pressure_range!r}") from None
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ParameterError("pressure_range", f"must be finite with low < high, got "
                                                   f"{self.pressure_range!r}")
        object.__setattr__(self, "pressure_range", (low, high))
        _positive("pressure_resolution", self.pressure_resolution)
        if self.sample_rate is not None:
            _positive("sample_rate", self.sample_rate, MAX_SAMPLE_RATE)
        for name in ("accel_noise", "gyro_noise", "pressure_noise"):
            _positive(name, getattr(self, name), zero=True)
        if isinstance(self.seed, bool) or not isinstance(self.seed, numbers.Integral) \
                or not 0 <= self.seed <= MAX_SEED:
            raise ParameterError("seed", f"must be an integer from 0 to 2**64 - 1, got "
                                         f"{self.seed!r}")

    @classmethod
    def from_dict(cls, values: dict) -> "SensorSpec":
        """A SensorSpec from a mapping of its field names (a TOML table).

        Parameters
        ----------
        values : dict
            Field name -> value, in the fields' units (``pressure_range`` a
            (low, high) pair in Pa); fields not given keep their defaults.

        Returns
        -------
        SensorSpec

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``sensors`` for an unknown key, or the field whose value is
            out of its range.
        """
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ParameterError("sensors", f"unknown setting(s) {', '.join(unknown)}; known: "
                                            f"{', '.join(sorted(known))}")
        return cls(**values)

    @property
    def noisy(self):
        """True if any of the analog channels gets noise (a noise setting > 0)."""
        return self.accel_noise > 0 or self.gyro_noise > 0 or self.pressure_noise > 0


def load_sensor_spec(path) -> SensorSpec:
    """A SensorSpec from the ``[sensors]`` table of a TOML file.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file; its ``[sensors]`` keys are the SensorSpec fields
        (``pressure_range = [low, high]`` in Pa), the rest default.

    Returns
    -------
    SensorSpec

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file: no ``[sensors]`` table, an unknown key or a value out
        of its range (the message names the setting).
    """
    path = file_path(path)
    data = read_toml(path)
    if not isinstance(data.get("sensors"), dict):
        raise FileFormatError(path, None, "expected a [sensors] table")
    try:
        return SensorSpec.from_dict(data["sensors"])
    except ParameterError as exc:
        raise FileFormatError(path, None, str(exc)) from None


def _positive(name, value, high=math.inf, zero=False):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not math.isfinite(value) or value > high or value < 0 or (value == 0 and not zero):
        bound = "[0" if zero else "(0"
        raise ParameterError(name, f"must lie in {bound}, {high:g}], got {value!r}")


@dataclass
class InstrumentRows:
    """What the instruments see at rows (arrays of one length): time [s],
    frame pitch [rad] and rate, the DAS box's kinematic acceleration along
    frame x and z [m/s^2], the wheels' angles and rates relative to the frame
    (theta_R, theta_F) and the brake line pressures [Pa]."""

    time: np.ndarray
    pitch: np.ndarray
    pitch_rate: np.ndarray
    acc_x: np.ndarray
    acc_z: np.ndarray
    theta_front: np.ndarray
    theta_rear: np.ndarray
    rate_front: np.ndarray
    rate_rear: np.ndarray
    p_front: np.ndarray
    p_rear: np.ndarray


def instrument_rows(model, times, q, u, acc_x, acc_z, pressures) -> InstrumentRows:
    """What the instruments see, taken from the rows of a run.

    Parameters
    ----------
    model : BrakingModel
        The model the rows belong to (its coordinate index).
    times : array_like
        Row times [s], shape (N,).
    q, u : numpy.ndarray
        Full coordinates and speeds at the rows, shape (N, n) (SI units:
        m, rad, m/s, rad/s).
    acc_x, acc_z : array_like
        Kinematic acceleration of the data-acquisition box along frame x and
        z [m/s^2], shape (N,).
    pressures : array_like
        (front, rear) brake line pressures [Pa], shape (N, 2).

    Returns
    -------
    InstrumentRows
    """
    i = model.index
    pressures = np.asarray(pressures, float)
    return InstrumentRows(np.asarray(times, float), q[:, i("pitch")], u[:, i("pitch")],
                          np.asarray(acc_x, float), np.asarray(acc_z, float),
                          q[:, i("theta_F")], q[:, i("theta_R")],
                          u[:, i("theta_F")], u[:, i("theta_R")],
                          pressures[:, 0], pressures[:, 1])


def sensor_readings(model, spec: SensorSpec, rows: InstrumentRows) -> dict:
    """The instruments' readings at the rows of one run (one block).

    Parameters
    ----------
    model : BrakingModel
        The model of the run (gravity, slope and wheel radius R0).
    spec : SensorSpec
        The instruments' settings.
    rows : InstrumentRows
        What the instruments see at the rows.

    Returns
    -------
    dict
        Column name -> array over the rows, in the units of ``UNITS``.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``sensors`` if ``spec`` is not a SensorSpec.
    """
    return Instruments(model, spec).read(rows)


class Instruments:
    """The instruments of one run, read block by block (see the module): the
    C of bm_sensors.c (bikemodels._native.sensors), the FMU's, row by row.

    Parameters
    ----------
    model : BrakingModel
        The model of the run (gravity, slope and wheel radius R0).
    spec : SensorSpec
        The instruments' settings.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``sensors`` if ``spec`` is not a SensorSpec.
    """

    def __init__(self, model, spec: SensorSpec):
        if not isinstance(spec, SensorSpec):
            raise ParameterError("sensors", f"must be a SensorSpec, got {type(spec).__name__}")
        v = model.parameters.values
        self.spec = spec
        low, high = spec.pressure_range
        self.native = _native.Instruments(
            spec.teeth, spec.speed_timeout, spec.timer_resolution, low, high,
            spec.pressure_resolution, spec.sample_rate or 0.0, spec.accel_noise,
            spec.gyro_noise, spec.pressure_noise, spec.seed, v["g"], v["slope"], v["R0"])

    def read(self, rows: InstrumentRows) -> dict:
        """The readings at the next block of rows, carrying the pulse times,
        held samples and noise generator on from the block before.

        Parameters
        ----------
        rows : InstrumentRows
            The block's rows, times after the previous block's.

        Returns
        -------
        dict
            Column name -> array over the rows, in the units of ``UNITS``.
        """
        out = self.native.read(rows.time, rows.pitch, rows.pitch_rate, rows.acc_x, rows.acc_z,
                               rows.theta_front, rows.theta_rear, rows.rate_front,
                               rows.rate_rear, rows.p_front, rows.p_rear)
        return {name: out[:, k] for k, name in enumerate(_native.READINGS)}

    def read_row(self, time, pitch, pitch_rate, acc_x, acc_z, theta_front, theta_rear,
                 rate_front, rate_rear, p_front, p_rear) -> dict:
        """The readings at one row, as ``read`` of that one row.

        Parameters
        ----------
        time : float
            [s], after the previous row's.
        pitch, pitch_rate : float
            Frame pitch [rad] and its rate [rad/s], positive nose down.
        acc_x, acc_z : float
            Kinematic acceleration of the data-acquisition box along frame x
            and z [m/s^2].
        theta_front, theta_rear : float
            Wheel angles relative to the frame [rad].
        rate_front, rate_rear : float
            Their rates [rad/s].
        p_front, p_rear : float
            Brake line pressures [Pa].

        Returns
        -------
        dict
            Column name -> float, in the units of ``UNITS``.
        """
        return dict(zip(_native.READINGS, self.native.read_row(
            time, pitch, pitch_rate, acc_x, acc_z, theta_front, theta_rear, rate_front,
            rate_rear, p_front, p_rear)))
