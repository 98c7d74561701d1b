"""The paper's manoeuvre: start, (accelerate,) free roll, brake, stop.

Maier et al. 2017 section 2.3.4: (1) starting: here the static equilibrium
is solved, not waited for; (2) accelerating: a drive torque on the rear
wheel until the target speed (``accelerate=True``; by default the state of
steady rolling at the target speed is solved from the static equilibrium,
``BrakingModel.steady_rolling``: the state the paper's free-rolling phase
settles to); (3) free rolling; (4) braking with
the pressure input, time 0 of the series = start of braking; (5) stopping:
when the input ends or the bike stands (speed below ``stop_speed``).

Integration: SUNDIALS CVODE (BDF) in C on the native reduced right-hand
side (stiff: the atan pad-friction law has time constants of tens of
microseconds near lock), with the input table interpolated in C, per-state
absolute tolerances (``absolute_tolerances``) and the events (front
lock-up, rear lift-off and landing, nose-over, standstill) located by its
root finding on named event functions, not by scanning samples; scipy's
Radau/BDF/LSODA on the same right-hand side are the baseline
(``method=``, scipy_baseline.py). The signals, events and summary are
computed from the states in signals.py.
"""
from __future__ import annotations

import math
import numbers
import time as _time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..errors import BikemodelsError, ParameterError
from .inputs import PressureSeries
from .limits import MAX_DRIVE_TORQUE, MAX_SPEED
from .model import BrakingModel, Equilibrium
from .sensors import SensorSpec
from .signals import UNITS, event_report, input_function, signal_columns, summary
from .tolerances import absolute_tolerances

# Rear lift-off and landing: the rear tyre this far clear of the road. A
# threshold above zero keeps a grazing touch (the wheel unloading to exactly
# zero deflection and back) from being a pair of roots CVODE cannot separate,
# and is what a lift-off sensor sees (the paper measures the height by laser).
LIFT_CLEARANCE = 1e-3  # m
# A sample time this close to an input breakpoint is moved onto it: CVODE
# restarts at each breakpoint and cannot step to a sample a few units of
# roundoff past it (a CSV time 0.4000000000000004 against the sample
# 0.4000000000000005 stopped the run). Far above the roundoff of times up
# to inputs.MAX_DURATION (~1e-13 s), far below inputs.MIN_INTERVAL.
TIME_SNAP = 1e-10  # s
# Bounds of the manoeuvre's settings (the pressure series has its own, inputs.py).
MAX_FREE_ROLL = 60.0  # s
MAX_AFTER = 600.0  # s, simulated after the input ends
MAX_SAMPLE_RATE = 1e6  # Hz
MAX_OUTPUT_ROWS = 2_000_000  # samples of one run (34 signals each, the readings included)
METHODS = ("native", "Radau", "BDF", "LSODA")


@dataclass
class Manoeuvre:
    """The paper's manoeuvre (Maier et al. 2017 section 2.3.4): start,
    (accelerate,) free roll, brake, stop.

    Parameters
    ----------
    speed : float
        Target speed [m/s], in (0, MAX_SPEED]: the steady rolling the free
        roll starts from, as in the paper's manoeuvre. The free roll loses a
        little of it to rolling resistance before the braking starts (0.17 %
        in the default 0.2 s at 25 km/h): the speed at the start of braking is
        the signals' ``vehicle_speed`` at time 0 (``free_roll`` near 0 for a
        run that brakes from ``speed`` itself).
    pressure : ~bikemodels.braking.inputs.PressureSeries
        The brake pressure input; its time 0 is the start of braking.
    free_roll : float, optional
        Free rolling before braking [s], in [0, 60].
    accelerate : bool, optional
        Reach ``speed`` by a drive torque from standstill (True) instead of
        starting from the solved steady rolling state (False).
    drive_torque : float, optional
        Drive torque while accelerating [N m], in (0, MAX_DRIVE_TORQUE].
    after : float, optional
        Simulated time after the input ends [s], in [0, 600].
    stop_speed : float, optional
        The run ends below this speed [m/s], in (0, ``speed``].
    sample_rate : float, optional
        Output samples per second [Hz], in (0, 1e6].
    rtol, atol : float, optional
        Integrator tolerances, in (0, 0.1] (``atol`` scaled per state, see
        ``tolerances.absolute_tolerances``).
    stop_at_nose_over : bool, optional
        End the run at nose-over.
    sensors : ~bikemodels.braking.sensors.SensorSpec, optional
        The instruments whose readings the signals include.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the field that is of the wrong type or out of range, or
        ``sample_rate`` when the run would give more than MAX_OUTPUT_ROWS
        samples.
    """
    speed: float  # m/s at the start of the free roll
    pressure: PressureSeries
    free_roll: float = 0.2  # s
    accelerate: bool = False
    drive_torque: float = 40.0  # N m while accelerating
    after: float = 0.0  # s simulated after the input ends
    stop_speed: float = 0.05  # m/s
    sample_rate: float = 1000.0  # Hz
    rtol: float = 1e-6
    atol: float = 1e-8
    stop_at_nose_over: bool = True
    sensors: SensorSpec = field(default_factory=SensorSpec)  # the instruments' readings

    def __post_init__(self):
        _check_number("speed", self.speed, 0, MAX_SPEED, "m/s", low_open=True)
        if not isinstance(self.pressure, PressureSeries):
            raise ParameterError("pressure", "must be a PressureSeries (inputs.trapezoid, "
                                 "inputs.read_pressure_csv)")
        _check_number("free_roll", self.free_roll, 0, MAX_FREE_ROLL, "s")
        _check_number("after", self.after, 0, MAX_AFTER, "s")
        _check_number("drive_torque", self.drive_torque, 0, MAX_DRIVE_TORQUE, "N m",
                      low_open=True)
        _check_number("stop_speed", self.stop_speed, 0, self.speed, "m/s (the speed)",
                      low_open=True)
        _check_number("sample_rate", self.sample_rate, 0, MAX_SAMPLE_RATE, "Hz", low_open=True)
        for key in ("accelerate", "stop_at_nose_over"):
            if not isinstance(getattr(self, key), bool):
                raise ParameterError(key, f"must be True or False, got {getattr(self, key)!r}")
        if not isinstance(self.sensors, SensorSpec):
            raise ParameterError("sensors", f"must be a SensorSpec, got "
                                            f"{type(self.sensors).__name__}")
        _check_number("rtol", self.rtol, 0, 1e-1, "", low_open=True)
        _check_number("atol", self.atol, 0, 1e-1, "", low_open=True)
        rows = (max(self.free_roll, 1e-3) + self.pressure.duration + self.after) \
            * self.sample_rate
        if rows > MAX_OUTPUT_ROWS:
            raise ParameterError("sample_rate", f"{self.sample_rate:g} Hz over "
                                 f"{rows / self.sample_rate:g} s gives {rows:.3g} samples; at "
                                 f"most {MAX_OUTPUT_ROWS} (manoeuvre.MAX_OUTPUT_ROWS)")


def _check_number(name, value, lo, hi, unit, low_open=False):
    """A real number in [lo, hi] (or (lo, hi]), else a ParameterError naming it."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not math.isfinite(value) or value > hi or value < lo \
            or (low_open and value == lo):
        unit = f" {unit}" if unit else ""
        raise ParameterError(name, f"must lie in {'(' if low_open else '['}{lo:g}, {hi:g}]"
                                   f"{unit}, got {value!r}")


@dataclass
class BrakingResult:
    """The result of :func:`run`.

    Attributes
    ----------
    signals : pandas.DataFrame
        Time series at the sample rate (SI units; ``signals.attrs["units"]``
        gives each column's).
    events : dict
        Front lock-up, rear lift-off and landing, nose-over and standstill,
        with their times [s] and states.
    summary : dict
        The run's key numbers (stopping distance, final speed, peak
        deceleration, the static loads; see
        :func:`bikemodels.braking.signals.summary`).
    stats : dict
        Integrator counts, the simulated and wall times [s] and what ended the
        run.
    equilibrium : ~bikemodels.braking.model.Equilibrium
        The static equilibrium the run started from.
    states : numpy.ndarray
        The reduced states at ``signals.time``.
    """
    signals: pd.DataFrame
    events: dict
    summary: dict
    stats: dict
    equilibrium: Equilibrium
    states: np.ndarray = field(repr=False, default=None)  # reduced states at signals.time

    def to_dict(self):
        """The result as plain data (JSON-ready).

        Returns
        -------
        dict
            ``events``, ``summary`` and every signal as a list of floats.
        """
        return {"events": self.events, "summary": self.summary,
                "signals": {c: [float(x) for x in self.signals[c]] for c in self.signals}}


@dataclass(frozen=True)
class RunEvent:
    """One event of the run, for either integrator: the zero crossing of a
    generated event function (kind "function") or of an entry of the reduced
    state ("state") minus ``level``."""

    name: str
    kind: str
    target: str
    level: float = 0.0
    direction: int = 0  # +1 rising crossings only, -1 falling only, 0 both
    terminal: bool = False


@dataclass
class Plan:
    """What an integrator is given: the time span, the sample times, the
    input table, the tolerances, the longest step and the events."""

    t_roll: float  # start of the free roll (< 0; braking starts at 0)
    t_end: float
    samples: np.ndarray
    input_times: np.ndarray
    input_rows: np.ndarray  # [p_front, p_rear, T_drive] per input time
    rtol: float
    atol: np.ndarray  # per state (absolute_tolerances)
    max_step: float  # 0: no limit
    events: list  # of RunEvent
    inputs: object = field(init=False)  # r(t) of the table (input_function)

    def __post_init__(self):
        self.inputs = input_function(self.input_times, self.input_rows)


@dataclass
class Trajectory:
    """What an integrator returns: reduced states at the sample times (and at
    a terminal event), the events it located (name, time, y; by time), why
    it ended, its counts, and the warm start of each row's projection (one
    per row, or one vector for a chain)."""

    times: np.ndarray
    states: np.ndarray
    q_guess: np.ndarray
    found: list
    ended: str
    counts: dict  # steps, rhs_evaluations, jacobians (, rejected)


def _input_table(m, t_roll):
    """Breakpoints and rows [p_front, p_rear, T_drive] of the whole run."""
    series = m.pressure
    times = [t_roll] + list(series.time)
    rear = series.rear if series.rear is not None else np.zeros_like(series.front)
    rows = [[0.0, 0.0, 0.0]] + [[f, r, 0.0] for f, r in zip(series.front, rear)]
    if t_roll >= 0:
        raise ParameterError("free_roll", "must be positive")
    return np.array(times, float), np.array(rows, float)


def _events(m):
    """The events the run locates: rear lift-off / landing, front lock-up,
    nose-over (terminal unless ``stop_at_nose_over`` is off), standstill."""
    return [
        RunEvent("rear_contact", "function", "rear_contact", level=-LIFT_CLEARANCE),
        RunEvent("front_lock", "function", "front_lock", direction=-1),
        RunEvent("nose_over", "function", "nose_over", direction=1,
                 terminal=m.stop_at_nose_over),
        RunEvent("standstill", "state", "u_x", level=m.stop_speed, direction=-1,
                 terminal=True),
    ]


def _plan(model, m) -> Plan:
    """From the start of the free roll (at least 1 ms before braking) to the
    end of the input plus ``after``, sampled at ``sample_rate``."""
    t_roll = -max(m.free_roll, 1e-3)
    times_in, table = _input_table(m, t_roll)
    t_end = m.pressure.duration + m.after
    samples = np.arange(t_roll, t_end, 1.0 / m.sample_rate)
    samples = np.append(samples, t_end) if t_end - samples[-1] > 1e-9 else samples
    samples = _snap_to_breakpoints(samples, times_in)
    return Plan(t_roll, t_end, samples, times_in, table, m.rtol,
                absolute_tolerances(model, m.atol), model.road_max_step(m.speed), _events(m))


def _snap_to_breakpoints(samples, breakpoints):
    """The samples, those within TIME_SNAP of an input breakpoint moved onto it."""
    k = np.clip(np.searchsorted(breakpoints, samples), 1, len(breakpoints) - 1)
    left, right = breakpoints[k - 1], breakpoints[k]
    nearest = np.where(samples - left < right - samples, left, right)
    return np.where(np.abs(nearest - samples) <= TIME_SNAP, nearest, samples)


def _start(model, m, stats):
    """(y, q) at the start of the free roll: steady rolling at the target
    speed (slips balancing the rolling resistance, not the no-slip state
    that would start with a transient), or accelerated to it."""
    if not m.accelerate:
        return model.rolling_start(m.speed)
    y, q, stats["accelerating_time"] = model.accelerated_start(m.speed, m.drive_torque, m.rtol,
                                                               m.atol)
    return y, q


def run(model: BrakingModel, manoeuvre: Manoeuvre, method="native") -> BrakingResult:
    """Integrate the manoeuvre: time series, events and summary.

    ``method="native"``: SUNDIALS CVODE (BDF) in C with the input table
    interpolated in C and the events located by the integrator, no Python per
    step. ``"Radau"``, ``"BDF"``, ``"LSODA"``: scipy's integrator on the native
    right-hand side (one Python call per evaluation; the baseline of
    bench/bench_braking.py).

    Parameters
    ----------
    model : ~bikemodels.braking.model.BrakingModel
        The bicycle, rider and road.
    manoeuvre : Manoeuvre
        Speeds, input and settings of the run.
    method : str, optional
        One of :data:`METHODS`.

    Returns
    -------
    BrakingResult

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``model``, ``manoeuvre`` or ``method`` when it is of the wrong
        type or unknown.
    ~bikemodels.errors.BikemodelsError
        If the integration fails (the message gives CVODE's or the
        projection's reason).
    """
    m = manoeuvre
    if not isinstance(model, BrakingModel):
        raise ParameterError("model", f"must be a BrakingModel, got {type(model).__name__}")
    if not isinstance(m, Manoeuvre):
        raise ParameterError("manoeuvre", f"must be a Manoeuvre, got {type(m).__name__}")
    if method not in METHODS:
        raise ParameterError("method", f"unknown integrator {method!r}; known: "
                                       f"{', '.join(METHODS)}")
    wall = _time.perf_counter()
    eq = model.static_equilibrium()
    stats = {"method": method}
    y0, q0 = _start(model, m, stats)
    plan = _plan(model, m)
    if method == "native":
        trajectory = _integrate(model, plan, y0, q0)
    else:
        from .scipy_baseline import integrate  # imports this module's Plan and Trajectory
        trajectory = integrate(model, plan, method, y0, q0)
    stats.update(trajectory.counts)
    stats["simulated_time"] = float(trajectory.times[-1] - plan.t_roll)
    stats["ended_by"] = trajectory.ended
    columns = signal_columns(model, trajectory.times, trajectory.states, plan.inputs,
                             trajectory.q_guess, m.sensors)
    events = event_report(model, trajectory.found, columns, plan.inputs, q0)
    signals = pd.DataFrame(columns)
    signals.attrs["units"] = dict(UNITS)
    stats["wall_time"] = _time.perf_counter() - wall
    return BrakingResult(signals, events, summary(eq, columns), stats, eq, trajectory.states)


def _integrate(model, plan, y0, q0) -> Trajectory:
    """The run by CVODE in C: inputs interpolated and events located there."""
    nat = model.native
    events = [nat.event(e.kind, e.target, level=e.level, direction=e.direction,
                        terminal=e.terminal, name=e.name) for e in plan.events]
    try:
        Y, info = nat.integrate(y0, plan.samples, model.p, q_guess=q0, method="stiff",
                                rtol=plan.rtol, atol=plan.atol,
                                inputs=(plan.input_times, plan.input_rows), events=events,
                                max_step=plan.max_step)
    except ValueError as exc:  # NativeModelError: CVODE or the projection failed
        raise BikemodelsError(f"braking manoeuvre: {exc}") from None
    times = np.asarray(info["t"])
    q_rows = info["q_rows"]
    term = info["termination"]
    if term is not None:  # the state at a terminal event ends the rows
        t_final, y_final = float(info["t_stop"]), np.asarray(info["y_stop"])
        if times.size == 0 or times[-1] < t_final - 1e-12:
            times = np.append(times, t_final)
            Y = np.vstack([Y, y_final])
            q_rows = np.vstack([q_rows, info["q_stop"]])
    return Trajectory(times, Y, q_rows,
                      [(e["name"], float(e["time"]), np.asarray(e["y"])) for e in info["events"]],
                      term["name"] if term is not None else "input ended",
                      {"steps": info["steps"], "rhs_evaluations": info["evaluations"],
                       "jacobians": info.get("jacobians"), "rejected": info.get("rejected")})
