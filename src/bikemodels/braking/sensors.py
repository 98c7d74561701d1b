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
  before the pressure's clipping and quantisation), one draw per sample.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields

import numpy as np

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
# the channels noise is added to, in the order of the draws
_ANALOG = ("imu_fx", "imu_fz", "imu_pitch_rate", "front_pressure_sensor",
           "rear_pressure_sensor")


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
                or self.seed < 0:
            raise ParameterError("seed", f"must be an integer >= 0, got {self.seed!r}")

    @classmethod
    def from_dict(cls, values: dict) -> "SensorSpec":
        """From a mapping of field names (a TOML table); unknown keys refused."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ParameterError("sensors", f"unknown setting(s) {', '.join(unknown)}; known: "
                                            f"{', '.join(sorted(known))}")
        return cls(**values)

    @property
    def noisy(self):
        return self.accel_noise > 0 or self.gyro_noise > 0 or self.pressure_noise > 0


def load_sensor_spec(path) -> SensorSpec:
    """A SensorSpec from the ``[sensors]`` table of a TOML file (keys: the
    SensorSpec fields; ``pressure_range = [low, high]``; the rest default)."""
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
    """InstrumentRows from rows of full q, u, the frame accelerations and the
    (front, rear) pressures (an (N, 2) array)."""
    i = model.index
    pressures = np.asarray(pressures, float)
    return InstrumentRows(np.asarray(times, float), q[:, i("pitch")], u[:, i("pitch")],
                          np.asarray(acc_x, float), np.asarray(acc_z, float),
                          q[:, i("theta_F")], q[:, i("theta_R")],
                          u[:, i("theta_F")], u[:, i("theta_R")],
                          pressures[:, 0], pressures[:, 1])


def sensor_readings(model, spec: SensorSpec, rows: InstrumentRows) -> dict:
    """The readings (column name -> array, ``UNITS``) at the rows of one run."""
    return Instruments(model, spec).read(rows)


class _PulseWheel:
    """One wheel-speed sensor: the pulse times so far with the speed each
    pulse gave (the last two kept between blocks), the tooth the wheel was
    on at the last row and the pulses counted."""

    def __init__(self, arc, tick):
        self.arc, self.tick = arc, tick
        self.pulses = np.empty(0)  # capture times, increasing
        self.speeds = np.empty(0)  # the derived speed from each pulse on (rad/s; 0: no interval)
        self.count = 0
        self.last = None  # (time, angle, tooth) of the last row

    def start(self, t0, angle0, rate0):
        """Before the first row: the wheel turning steadily at rate0."""
        self.last = (t0, angle0, math.floor(angle0 / self.arc))
        if rate0 == 0:
            return
        tooth = self.last[2] + (0 if rate0 > 0 else 1)
        since = (angle0 - tooth * self.arc) / rate0  # >= 0: time since that tooth passed
        self._add(t0 - since - np.array([self.arc / abs(rate0), 0.0]))

    def _add(self, times):
        """Pulses at these times (increasing), captured by the timer."""
        captured = np.floor(times / self.tick) * self.tick
        pulses = np.concatenate([self.pulses, captured])
        ticks = np.maximum(np.round(np.diff(pulses) / self.tick), 1.0)  # a pulse a tick
        speeds = np.concatenate([[0.0], self.arc / (ticks * self.tick)])  # the first: none
        self.speeds = np.concatenate([self.speeds, speeds[len(self.speeds):]])
        self.pulses = pulses

    def advance(self, times, angles):
        """The pulses between the last row and the rows; pulses counted at the rows."""
        t_last, a_last, k_last = self.last
        k = np.floor(angles / self.arc)
        crossed = np.abs(k - np.concatenate(([k_last], k[:-1])))
        counts = self.count + np.cumsum(crossed)
        before, self.count = self.count, int(counts[-1])
        if self.count != before:  # a tooth boundary in the block
            t = np.concatenate([[t_last], times])
            a = np.concatenate([[a_last], angles])
            kk = np.concatenate([[k_last], k])
            new = []
            for j in np.flatnonzero(crossed) + 1:  # rows after a tooth boundary
                step = 1 if kk[j] > kk[j - 1] else -1
                # the boundaries crossed, in the order the wheel reaches them
                levels = np.arange(kk[j - 1] + (step > 0), kk[j] + (step > 0), step) * self.arc
                new.append(t[j - 1] + (levels - a[j - 1]) / (a[j] - a[j - 1]) * (t[j] - t[j - 1]))
            self._add(np.concatenate(new))
        self.last = (times[-1], angles[-1], k[-1])
        return counts

    def speed_at(self, times, radius, timeout):
        """The derived speed [m/s] at the times (each at or after the pulses it sees)."""
        if self.pulses.size == 0:
            return np.zeros(len(times))
        n = np.searchsorted(self.pulses, times, side="right") - 1  # the last pulse at or before
        fresh = (n >= 0) & (times - self.pulses[n] <= timeout)
        return np.where(fresh, self.speeds[n], 0.0) * radius

    def forget(self):
        """Keep the last two pulses only (all a later reading needs)."""
        self.pulses, self.speeds = self.pulses[-2:], self.speeds[-2:]


class Instruments:
    """The instruments of one run, read block by block (see the module)."""

    def __init__(self, model, spec: SensorSpec):
        if not isinstance(spec, SensorSpec):
            raise ParameterError("sensors", f"must be a SensorSpec, got {type(spec).__name__}")
        v = model.parameters.values
        self.spec = spec
        self.g, self.slope, self.radius = v["g"], v["slope"], v["R0"]
        arc = 2 * math.pi / spec.teeth
        self.wheels = {"front": _PulseWheel(arc, spec.timer_resolution),
                       "rear": _PulseWheel(arc, spec.timer_resolution)}
        self.rng = np.random.default_rng(spec.seed) if spec.noisy else None
        self.previous = None  # the last row's analog values (time, dict), for interpolation
        self.held = None  # (sample index, readings at that sample)

    def read(self, rows: InstrumentRows) -> dict:
        if self.previous is None:
            for name, wheel in self.wheels.items():
                wheel.start(rows.time[0], getattr(rows, f"theta_{name}")[0],
                            getattr(rows, f"rate_{name}")[0])
        analog = self._analog(rows)
        counts = {name: wheel.advance(rows.time, getattr(rows, f"theta_{name}"))
                  for name, wheel in self.wheels.items()}
        if self.spec.sample_rate is None:
            out = self._sampled(rows.time, analog)
        else:
            out = self._sample_and_hold(rows.time, analog)
        for wheel in self.wheels.values():
            wheel.forget()
        self.previous = (rows.time[-1], {key: col[-1] for key, col in analog.items()})
        return {"imu_fx": out["imu_fx"], "imu_fz": out["imu_fz"],
                "imu_pitch_rate": out["imu_pitch_rate"],
                "front_wheel_pulses": counts["front"].astype(float),
                "rear_wheel_pulses": counts["rear"].astype(float),
                "front_pulse_speed": out["front_pulse_speed"],
                "rear_pulse_speed": out["rear_pulse_speed"],
                "front_pressure_sensor": out["front_pressure_sensor"],
                "rear_pressure_sensor": out["rear_pressure_sensor"]}

    def _analog(self, rows):
        """The true values of the analog channels at the rows."""
        lean = self.slope - rows.pitch  # gravity's angle to the frame's vertical
        return {"imu_fx": rows.acc_x + self.g * np.sin(lean),
                "imu_fz": rows.acc_z + self.g * np.cos(lean),
                "imu_pitch_rate": np.asarray(rows.pitch_rate, float),
                "front_pressure_sensor": rows.p_front, "rear_pressure_sensor": rows.p_rear}

    def _sampled(self, times, analog):
        """The readings of samples taken at the times, the analog values given."""
        out = {key: np.array(col, float) for key, col in analog.items()}
        if self.rng is not None:
            s = self.spec
            sigma = np.array([s.accel_noise, s.accel_noise, s.gyro_noise, s.pressure_noise,
                              s.pressure_noise])
            noise = self.rng.standard_normal((len(times), len(_ANALOG))) * sigma
            for j, key in enumerate(_ANALOG):
                out[key] = out[key] + noise[:, j]
        for key in ("front_pressure_sensor", "rear_pressure_sensor"):
            out[key] = self._pressure(out[key])
        for name, wheel in self.wheels.items():
            out[f"{name}_pulse_speed"] = wheel.speed_at(times, self.radius,
                                                        self.spec.speed_timeout)
        return out

    def _pressure(self, p):
        low, high = self.spec.pressure_range
        res = self.spec.pressure_resolution
        # np.minimum / np.maximum, not np.clip: several times faster on the
        # plant's one-row blocks
        codes = np.rint((np.minimum(np.maximum(p, low), high) - low) / res)
        return low + np.minimum(codes, math.floor((high - low) / res)) * res

    def _sample_and_hold(self, times, analog):
        """Each row reads the last sample at or before it."""
        rate = self.spec.sample_rate
        index = np.floor(times * rate + 1e-9).astype(np.int64)  # roundoff: a row on an instant
        t_prev = np.concatenate([[self.previous[0]], times[:-1]]) if self.previous \
            else np.concatenate([[times[0]], times[:-1]])
        prev = {key: np.concatenate([[self.previous[1][key]] if self.previous else col[:1],
                                     col[:-1]]) for key, col in analog.items()}
        last_index = self.held[0] if self.held else None
        new = np.ones(len(times), bool) if last_index is None else index > last_index
        new[1:] &= index[1:] > index[:-1]
        rows = np.flatnonzero(new)
        instants = index[rows] / rate
        # the analog values at the instants: linear between the row before and the row
        span = times[rows] - t_prev[rows]
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.where(span > 0, (instants - t_prev[rows]) / span, 1.0)
        w = np.clip(w, 0.0, 1.0)  # the first row ever: the instant before it reads it
        at = {key: (1 - w) * prev[key][rows] + w * col[rows] for key, col in analog.items()}
        samples = self._sampled(instants, at)
        # each row: the latest sample so far
        which = np.cumsum(new) - 1
        out = {}
        for key, col in samples.items():
            held = self.held[1][key] if self.held else np.nan
            values = np.concatenate([[held], col])
            out[key] = values[which + 1]
        if rows.size:
            self.held = (int(index[rows[-1]]), {key: col[-1] for key, col in samples.items()})
        return out
