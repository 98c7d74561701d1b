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
(``method=``).
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

from ..errors import BikemodelsError, ParameterError
from .inputs import PressureSeries
from .model import BrakingModel, Equilibrium, absolute_tolerances

UNITS = {
    "time": "s", "vehicle_speed": "m/s", "front_wheel_speed": "m/s",
    "rear_wheel_speed": "m/s", "front_brake_slip": "-", "pitch": "rad", "pitch_rate": "rad/s",
    "rear_lift_height": "m", "fork_deflection": "m", "sensor_acceleration": "m/s^2",
    "sensor_pitch_rate": "rad/s", "deceleration": "m/s^2", "front_load": "N",
    "rear_load": "N", "front_fx": "N", "rear_fx": "N", "front_pressure": "Pa",
    "rear_pressure": "Pa", "front_brake_torque": "N m", "rear_brake_torque": "N m",
    "com_behind_front_contact": "m", "com_height": "m", "closure_residual": "m", "energy": "J",
    "distance": "m",
}
DESCRIPTIONS = {
    "time": "time from the start of braking (negative: free rolling)",
    "vehicle_speed": "rear hub speed along the road",
    "front_wheel_speed": "front wheel circumferential speed omega R0",
    "rear_wheel_speed": "rear wheel circumferential speed omega R0",
    "front_brake_slip": "front braking slip (Vx - omega Re) / Vx (1 = locked)",
    "pitch": "frame pitch, positive nose down (ISO 8855)",
    "pitch_rate": "frame pitch rate, positive nose down",
    "rear_lift_height": "rear tyre above the road (0 while in contact; the lift-off and "
                        "landing events are at 1 mm)",
    "fork_deflection": "fork compression from top-out",
    "sensor_acceleration": "longitudinal acceleration at the data-acquisition box, frame x",
    "sensor_pitch_rate": "pitch rate at the data-acquisition box (gyro, frame y)",
    "deceleration": "deceleration of the combined centre of mass, positive braking: "
                    "-(Fx_rear + Fx_front) / m - g sin(slope) (Newton, exact)",
    "front_load": "front tyre vertical force", "rear_load": "rear tyre vertical force",
    "front_fx": "front tyre longitudinal force (ISO-W, negative braking)",
    "rear_fx": "rear tyre longitudinal force",
    "front_pressure": "front brake line pressure", "rear_pressure": "rear brake line pressure",
    "front_brake_torque": "front brake torque on the wheel",
    "rear_brake_torque": "rear brake torque on the wheel",
    "com_behind_front_contact": "combined centre of mass behind the front contact",
    "com_height": "combined centre of mass above the road",
    "closure_residual": "largest loop-closure residual",
    "energy": "kinetic + potential energy (gravity and springs)",
    "distance": "distance travelled since the start of braking",
}
LOCK_SLIP = 0.98  # lock-up: front wheel turning at less than 2 % of the road speed
# Rear lift-off and landing: the rear tyre this far clear of the road. A
# threshold above zero keeps a grazing touch (the wheel unloading to exactly
# zero deflection and back) from being a pair of roots CVODE cannot separate,
# and is what a lift-off sensor sees (the paper measures the height by laser).
LIFT_CLEARANCE = 1e-3  # m


@dataclass
class Manoeuvre:
    speed: float  # m/s at the start of braking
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

    def __post_init__(self):
        if not (isinstance(self.speed, (int, float)) and math.isfinite(self.speed)
                and 0 < self.speed <= 20):
            raise ParameterError("speed", f"must lie in (0, 20] m/s, got {self.speed!r}")
        if not isinstance(self.pressure, PressureSeries):
            raise ParameterError("pressure", "must be a PressureSeries (inputs.trapezoid, "
                                 "inputs.read_pressure_csv)")
        for key in ("free_roll", "after"):
            if not (math.isfinite(getattr(self, key)) and getattr(self, key) >= 0):
                raise ParameterError(key, "must be a non-negative time [s]")


@dataclass
class BrakingResult:
    signals: pd.DataFrame
    events: dict
    summary: dict
    stats: dict
    equilibrium: Equilibrium
    states: np.ndarray = field(repr=False, default=None)  # reduced states at signals.time

    def to_dict(self):
        return {"events": self.events, "summary": self.summary,
                "signals": {c: [float(x) for x in self.signals[c]] for c in self.signals}}


class _Rhs:
    """y' of the reduced ODE with time-dependent inputs (Python level: the
    scipy baseline); counts evaluations."""

    def __init__(self, model: BrakingModel, inputs, q_guess):
        self.model, self.inputs = model, inputs
        self.q = np.array(q_guess)
        self.calls = 0
        self.p = model.p

    def __call__(self, t, y):
        self.calls += 1
        ydot, q, _, _ = self.model.native.state_derivative(y, self.p, self.inputs(t), self.q)
        self.q = q
        return ydot


def input_function(times_in, table):
    """r(t) from an input table, linear between rows and held at the end
    rows (what the C integrators do); ``.rows(ts)`` gives many times at once."""
    def inputs(t):
        k = np.searchsorted(times_in, t, side="right") - 1
        if k < 0:
            return table[0].copy()
        if k >= len(times_in) - 1:
            return table[-1].copy()
        w = (t - times_in[k]) / (times_in[k + 1] - times_in[k])
        return (1 - w) * table[k] + w * table[k + 1]

    inputs.rows = lambda ts: np.column_stack([np.interp(ts, times_in, table[:, j])
                                              for j in range(table.shape[1])])
    return inputs


def _input_table(m, t_roll):
    """Breakpoints and rows [p_front, p_rear, T_drive] of the whole run."""
    series = m.pressure
    times = [t_roll] + list(series.time)
    rear = series.rear if series.rear is not None else np.zeros_like(series.front)
    rows = [[0.0, 0.0, 0.0]] + [[f, r, 0.0] for f, r in zip(series.front, rear)]
    if t_roll >= 0:
        raise ParameterError("free_roll", "must be positive")
    return np.array(times, float), np.array(rows, float)


def run(model: BrakingModel, manoeuvre: Manoeuvre, method="native") -> BrakingResult:
    """Integrate the manoeuvre; time series, events and summary.

    ``method="native"``: SUNDIALS CVODE (BDF) in C with the input table
    interpolated in C and the events located by the integrator, no Python
    per step. ``"Radau"``, ``"BDF"``, ``"LSODA"``: scipy's integrator on
    the native right-hand side (one Python call per evaluation; the
    baseline of bench/bench_braking.py)."""
    m = manoeuvre
    wall = _time.perf_counter()
    eq = model.static_equilibrium()
    nat, p = model.native, model.p
    stats = {"method": method}
    t_roll = -max(m.free_roll, 1e-3)
    # (1)-(2): start rolling at the target speed, or accelerate to it
    if m.accelerate:
        y0 = model.reduced(eq.q, eq.u)
        reach = nat.event("state", "u_x", level=m.speed, direction=1, terminal=True,
                          name="target_speed")
        try:
            Y, info = nat.integrate(y0, [0.0, 60.0], p, r=[0.0, 0.0, m.drive_torque],
                                    q_guess=eq.q, method="stiff", rtol=m.rtol,
                                    atol=absolute_tolerances(model, m.atol), events=[reach],
                                    max_step=model.road_max_step(m.speed))
        except ValueError as exc:
            raise BikemodelsError(f"accelerating: {exc}") from None
        if info["termination"] is None:
            raise ParameterError("speed", f"not reached within 60 s at {m.drive_torque} N m")
        y_start, q_start = info["y_stop"], info["q_stop"]
        stats["accelerating_time"] = info["t_stop"]
    else:
        # steady free rolling (slips balancing the rolling resistance), not
        # the no-slip state that would start with a transient
        y_start, q_start, _ = model.steady_rolling(eq.q, m.speed)
    times_in, table = _input_table(m, t_roll)
    t_end = m.pressure.duration + m.after
    dt = 1.0 / m.sample_rate
    t_eval = np.arange(t_roll, t_end, dt)
    t_eval = np.append(t_eval, t_end) if t_end - t_eval[-1] > 1e-9 else t_eval

    inputs = input_function(times_in, table)

    if method == "native":
        events = [
            nat.event("function", "rear_contact", level=-LIFT_CLEARANCE, direction=0,
                      name="rear_contact"),
            nat.event("function", "front_lock", direction=-1, name="front_lock"),
            nat.event("function", "nose_over", direction=1, terminal=m.stop_at_nose_over,
                      name="nose_over"),
            nat.event("state", "u_x", level=m.stop_speed, direction=-1, terminal=True,
                      name="standstill"),
        ]
        try:
            Y, info = nat.integrate(y_start, t_eval, p, q_guess=q_start, method="stiff",
                                    rtol=m.rtol, atol=absolute_tolerances(model, m.atol),
                                    inputs=(times_in, table), events=events,
                                    max_step=model.road_max_step(m.speed))
        except ValueError as exc:  # NativeModelError: CVODE or the projection failed
            raise BikemodelsError(f"braking manoeuvre: {exc}") from None
        times = np.asarray(info["t"])
        q_rows = info["q_rows"]
        found = [(e["name"], float(e["time"]), np.asarray(e["y"])) for e in info["events"]]
        term = info["termination"]
        stats.update(steps=info["steps"], rhs_evaluations=info["evaluations"],
                     jacobians=info.get("jacobians"), rejected=info.get("rejected"))
        if term is not None:
            t_final, y_final = float(info["t_stop"]), np.asarray(info["y_stop"])
            if times.size == 0 or times[-1] < t_final - 1e-12:
                times = np.append(times, t_final)
                Y = np.vstack([Y, y_final])
                q_rows = np.vstack([q_rows, info["q_stop"]])
        ended = term["name"] if term is not None else "input ended"
    else:
        Y, times, found, ended = _scipy_run(model, m, method, y_start, q_start, t_roll, t_end,
                                            times_in, inputs, t_eval, stats)
        q_rows = q_start  # no warm start per row: the rows are projected in a chain
    stats["simulated_time"] = float(times[-1] - t_roll)
    stats["ended_by"] = ended
    columns = _signals(model, times, Y, inputs, q_rows)
    # the report and summary read the arrays: a pandas column access deep-copies
    # the frame's attrs (the units), ~0.1 ms each
    ev = _event_report(model, found, columns, inputs, q_start)
    summary = _summary(eq, columns)
    signals = pd.DataFrame(columns)
    signals.attrs["units"] = dict(UNITS)
    stats["wall_time"] = _time.perf_counter() - wall
    return BrakingResult(signals, ev, summary, stats, eq, Y)


def _scipy_run(model, m, method, y0, q0, t_roll, t_end, times_in, inputs, t_eval, stats):
    nat, p = model.native, model.p
    rhs = _Rhs(model, inputs, q0)
    names = nat.event_names

    def make(name, index, direction, terminal, level=0.0):
        def f(t, y):
            _, q, u, _ = nat.state_derivative(y, p, inputs(t), rhs.q)
            x = y[len(y) - model.n_x:]
            return nat.evaluate("events", q=q, u=u, x=x, r=inputs(t), p=p)[index] - level
        f.direction, f.terminal, f.__name__ = direction, terminal, name
        return f

    i_ux = model.state_names.index("u_x")

    def standstill(t, y):
        return y[i_ux] - m.stop_speed
    standstill.direction, standstill.terminal = -1, True
    events = [make("rear_contact", names.index("rear_contact"), 0, False, -LIFT_CLEARANCE),
              make("front_lock", names.index("front_lock"), -1, False),
              make("nose_over", names.index("nose_over"), 1, m.stop_at_nose_over), standstill]
    cuts = sorted({t for t in times_in if t_roll < t < t_end} | {t_end})
    y, t0 = np.array(y0), t_roll
    found, sols, ended = [], [], "input ended"
    steps = 0
    for t1 in cuts:
        sol = solve_ivp(rhs, (t0, t1), y, method=method, rtol=m.rtol,
                        atol=absolute_tolerances(model, m.atol), events=events, dense_output=True,
                        max_step=model.road_max_step(m.speed) or np.inf)
        if sol.status < 0:
            raise ParameterError("manoeuvre", f"integration failed at t = {sol.t[-1]:.4f} s: "
                                              f"{sol.message}")
        steps += len(sol.t) - 1
        sols.append(sol)
        for e, ts, ys in zip(events, sol.t_events, sol.y_events):
            found += [(e.__name__, float(t), yy) for t, yy in zip(ts, ys)]
        y, t0 = sol.y[:, -1], float(sol.t[-1])
        if sol.status == 1:
            ended = next(e.__name__ for e, ts in zip(events, sol.t_events)
                         if e.terminal and len(ts))
            break
    found.sort(key=lambda item: item[1])
    times = t_eval[t_eval <= t0 + 1e-12]
    if times[-1] < t0 - 1e-12:
        times = np.append(times, t0)
    Y = np.empty((times.size, y.size))
    for k, t in enumerate(times):
        sol = next(s for s in sols if s.t[0] - 1e-12 <= t <= s.t[-1] + 1e-12)
        Y[k] = sol.sol(t)
    stats.update(steps=steps, rhs_evaluations=rhs.calls,
                 jacobians=sum(s.njev for s in sols))
    return Y, times, found, ended


def _full(model, Y, R, q_guess):
    """Full q, u, x and the full accelerations u' at rows of the reduced state.

    ``q_guess``: a warm start per row (the integrator's info["q_rows"], the
    coordinates of its last right-hand side before the row: 8-15 % faster than
    the chain on the lock-up run's 3650 rows, measured), or one vector: one
    chained C loop, each row's projection warm-started from the previous
    row's. (Splitting the rows over two threads gained nothing on these
    shared 2-vCPU machines, measured: not done.)"""
    nat, p = model.native, model.p
    Y, R = np.atleast_2d(Y), np.atleast_2d(R)
    per_row = np.ndim(q_guess) == 2
    ydot, q, u, _ = nat.state_derivative(Y, p, R, q_guess, chain=not per_row)
    x = np.ascontiguousarray(Y[:, Y.shape[1] - model.n_x:])
    udot = np.zeros_like(u)  # the independent entries: the state derivative's
    udot[:, model.ind_u] = ydot[:, len(model.ind_q):len(model.ind_q) + len(model.ind_u)]
    return q, u, x, udot


def _signals(model, times, Y, inputs, q_guess):
    """The output signals at the times: column name -> array (SI units, UNITS).

    ``q_guess``: one warm start, or one per row (see _full)."""
    nat, p = model.native, model.p
    r = inputs.rows(times) if hasattr(inputs, "rows") else np.array([inputs(t) for t in times])
    q, u, x, udot = _full(model, Y, r, q_guess)
    tyres = nat.evaluate_rows("tyres", q, u, p, x=x, r=r)
    pts = nat.evaluate_rows("points", q, u, p, x=x, r=r)
    sensor = nat.evaluate_rows("sensor", q, u, p, x=x, r=r)
    dependent = model.native.manifest["dependent_speeds"]
    if np.any(sensor[:, dependent]) or np.any(sensor[:, [model.n + k for k in dependent]]):
        udot, _ = nat.accelerations(q, u, p, r, x)  # the sensor sees a dependent speed
    energy = nat.evaluate_rows("energy", q, u, p, x=x, r=r)[:, 0]
    closure = np.max(np.abs(nat.evaluate_rows("holonomic", q, u, p, x=x, r=r)[:, :6]), axis=1)
    n = model.n
    acc_x = np.einsum("ij,ij->i", sensor[:, :n], udot) + sensor[:, 2 * n]
    i = model.index
    R0 = model.parameters.values["R0"]
    e = model.parameters.values["e_contact"]
    omega_f = u[:, i("pitch")] + u[:, i("theta_F")]
    omega_r = u[:, i("pitch")] + u[:, i("theta_R")]
    vx_f = tyres[:, 11]
    re_f = R0 - (tyres[:, 10] + np.sqrt(tyres[:, 10] ** 2 + e * e)) / 2
    with np.errstate(invalid="ignore", divide="ignore"):
        slip = np.where(np.abs(vx_f) > 0.1, (vx_f - omega_f * re_f) / np.abs(vx_f), np.nan)
    t_front, t_rear = model.brake_torques(q, u, r[:, 0], r[:, 1])
    x_brake = np.interp(0.0, times, q[:, i("x")]) if times[0] <= 0 else q[0, i("x")]
    return {
        "time": times,
        "vehicle_speed": u[:, i("x")],
        "front_wheel_speed": omega_f * R0,
        "rear_wheel_speed": omega_r * R0,
        "front_brake_slip": slip,
        "pitch": q[:, i("pitch")],
        "pitch_rate": u[:, i("pitch")],
        "rear_lift_height": np.maximum(-tyres[:, 3], 0.0),
        "fork_deflection": q[:, i("fork")],
        "sensor_acceleration": acc_x,
        "sensor_pitch_rate": u[:, i("pitch")],
        "deceleration": _com_deceleration(model, tyres[:, 1] + tyres[:, 8]),
        "front_load": tyres[:, 7], "rear_load": tyres[:, 0],
        "front_fx": tyres[:, 8], "rear_fx": tyres[:, 1],
        "front_pressure": r[:, 0], "rear_pressure": r[:, 1],
        "front_brake_torque": t_front, "rear_brake_torque": t_rear,
        "com_behind_front_contact": pts[:, 4] - pts[:, 0],
        "com_height": pts[:, 1],
        "closure_residual": closure,
        "energy": energy,
        "distance": q[:, i("x")] - x_brake,
    }


def _event_report(model, found, signals, inputs, q_guess):
    out = {"front_lockup": None, "rear_liftoff": None, "rear_landing": None, "nose_over": None}
    nat, p = model.native, model.p
    i_ux = model.state_names.index("u_x")
    i_uz = model.state_names.index("u_z")
    lifts, lands = [], []
    for name, t, y in found:
        if name == "front_lock" and out["front_lockup"] is None and t >= 0:
            out["front_lockup"] = {"time": t, "speed": float(y[i_ux])}
        elif name == "rear_contact":
            (lifts if y[i_uz] > 0 else lands).append((t, y))
        elif name == "nose_over" and out["nose_over"] is None:
            out["nose_over"] = {"time": t, "speed": float(y[i_ux])}
    if lifts:
        t, y = lifts[0]
        _, q, u, _ = nat.state_derivative(y, p, inputs(t), q_guess)
        tyres = nat.evaluate("tyres", q=q, u=u, x=y[len(y) - model.n_x:], p=p)
        out["rear_liftoff"] = {"time": t,
                               "deceleration": float(_com_deceleration(model,
                                                                       tyres[1] + tyres[8])),
                               "speed": float(y[i_ux])}
        after = [(tl, yl) for tl, yl in lands if tl > t]
        if after:
            tl, yl = after[0]
            window = (signals["time"] >= t) & (signals["time"] <= tl)
            peak = signals["rear_lift_height"][window].max()
            out["rear_landing"] = {"time": tl, "peak_height": float(peak),
                                   "speed": float(yl[i_ux])}
    return out


def _com_deceleration(model, fx_total):
    """-(sum of tyre Fx) / m - g sin(slope): the COM's deceleration along the road."""
    v = model.parameters.values
    mass = model.total_mass
    return -np.asarray(fx_total) / mass - v["g"] * math.sin(v["slope"])


def _summary(eq, signals):
    """Summary from the signal columns (name -> array)."""
    braking = signals["time"] >= 0

    def last(name):
        return float(signals[name][braking][-1])

    def peak(name, absolute=False):
        values = signals[name][braking]
        return float((np.abs(values) if absolute else values).max())

    any_braking = bool(np.any(braking))
    return {
        "stopping_distance": last("distance") if any_braking else 0.0,
        "final_speed": last("vehicle_speed") if any_braking else None,
        "peak_deceleration": peak("deceleration") if any_braking else 0.0,
        "peak_pitch_rate": peak("pitch_rate", absolute=True) if any_braking else 0.0,
        "peak_rear_lift_height": peak("rear_lift_height") if any_braking else 0.0,
        "total_mass": eq.total_mass,
        "com_height": eq.com_height,
        "com_to_front_contact": eq.com_to_front_contact,
        "static_front_load": eq.wheel_loads[1],
        "static_rear_load": eq.wheel_loads[0],
        "nose_over_deceleration_quasi_static": eq.nose_over_deceleration,
    }
