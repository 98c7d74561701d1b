"""The braking run's output signals, event report and summary, from its states.

Generated outputs are read by slot name (``native.output_slots``; the names
are codegen/braking_ebike.py's). ``body_signals`` holds the columns the
manoeuvre and the fixed-step plant share, so each is written once.
"""
from __future__ import annotations

import math

import numpy as np

from . import sensors as _sensors

UNITS = {
    "time": "s", "vehicle_speed": "m/s", "front_wheel_speed": "m/s",
    "rear_wheel_speed": "m/s", "front_brake_slip": "-", "pitch": "rad", "pitch_rate": "rad/s",
    "rear_lift_height": "m", "fork_deflection": "m", "sensor_acceleration": "m/s^2",
    "sensor_pitch_rate": "rad/s", "deceleration": "m/s^2", "front_load": "N",
    "rear_load": "N", "front_fx": "N", "rear_fx": "N", "front_pressure": "Pa",
    "rear_pressure": "Pa", "front_brake_torque": "N m", "rear_brake_torque": "N m",
    "com_behind_front_contact": "m", "com_height": "m", "closure_residual": "m", "energy": "J",
    "distance": "m", **_sensors.UNITS,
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
    "deceleration": "deceleration of the combined centre of mass along the road frame's x "
                    "(the slope's direction; horizontal under a road profile), positive "
                    "braking: -(x components of the tyre forces) / m + g sin(slope) "
                    "(Newton, exact)",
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
    "distance": "distance travelled since the start of braking", **_sensors.DESCRIPTIONS,
}


def input_function(times_in, table):
    """The inputs as a function of time, as the C integrators interpolate them:
    linear between rows, held at the end rows.

    Parameters
    ----------
    times_in : numpy.ndarray
        Row times [s], increasing.
    table : numpy.ndarray
        One row of inputs [p_front Pa, p_rear Pa, T_drive N m] per time.

    Returns
    -------
    callable
        ``r(t)`` -> one row; its ``rows(ts)`` gives many times at once.
    """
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


def body_signals(model, q, u, tyres, slots) -> dict:
    """The columns the run and the plant share.

    Parameters
    ----------
    model : ~bikemodels.braking.model.BrakingModel
        The model.
    q, u : numpy.ndarray
        Rows of full coordinates and speeds.
    tyres : numpy.ndarray
        Rows of the generated ``tyres`` output.
    slots : dict
        Its output slots (``native.output_slots("tyres")``).

    Returns
    -------
    dict
        ``vehicle_speed``, ``front_wheel_speed``, ``rear_wheel_speed`` [m/s],
        ``pitch`` [rad], ``pitch_rate`` [rad/s], ``fork_deflection``,
        ``rear_lift_height`` [m], ``front_load``, ``rear_load`` [N]: arrays,
        in the plant's order.
    """
    i = model.index
    R0 = model.parameters.values["R0"]
    return {
        "vehicle_speed": u[:, i("x")],
        "front_wheel_speed": (u[:, i("pitch")] + u[:, i("theta_F")]) * R0,
        "rear_wheel_speed": (u[:, i("pitch")] + u[:, i("theta_R")]) * R0,
        "pitch": q[:, i("pitch")], "pitch_rate": u[:, i("pitch")],
        "fork_deflection": q[:, i("fork")],
        "rear_lift_height": np.maximum(-tyres[:, slots["rear_deflection"]], 0.0),
        "front_load": tyres[:, slots["front_fz"]], "rear_load": tyres[:, slots["rear_fz"]],
    }


def full_states(model, Y, R, q_guess):
    """Full coordinates, speeds, extra states and accelerations at rows of the
    reduced state.

    ``q_guess``: a warm start per row (the integrator's info["q_rows"], the
    coordinates of its last right-hand side before the row: 8-15 % faster than
    the chain on the lock-up run's 3650 rows, measured), or one vector: one
    chained C loop, each row's projection warm-started from the previous
    row's. (Splitting the rows over two threads gained nothing on these
    shared 2-vCPU machines, measured: not done.)

    Parameters
    ----------
    model : ~bikemodels.braking.model.BrakingModel
        The model.
    Y : numpy.ndarray
        Rows of the reduced state.
    R : numpy.ndarray
        Rows of inputs [Pa, Pa, N m].
    q_guess : numpy.ndarray
        One warm start, or one per row.

    Returns
    -------
    q, u, x, udot : numpy.ndarray
        Per row: coordinates (m, rad), speeds (m/s, rad/s), the extra states
        (tyre slips) and the accelerations, independent entries only (the
        dependent ones 0).
    """
    nat, p = model.native, model.p
    Y, R = np.atleast_2d(Y), np.atleast_2d(R)
    per_row = np.ndim(q_guess) == 2
    ydot, q, u, _ = nat.state_derivative(Y, p, R, q_guess, chain=not per_row)
    x = np.ascontiguousarray(Y[:, Y.shape[1] - model.n_x:])
    udot = np.zeros_like(u)  # the independent entries: the state derivative's
    udot[:, model.ind_u] = ydot[:, len(model.ind_q):len(model.ind_q) + len(model.ind_u)]
    return q, u, x, udot


def frame_accelerations(model, sensor, udot):
    """The data-acquisition box's kinematic acceleration along frame x and z.

    Parameters
    ----------
    model : ~bikemodels.braking.model.BrakingModel
        The model.
    sensor : numpy.ndarray
        Rows of the generated ``sensor`` output (rows . u' + bias).
    udot : numpy.ndarray
        Rows of accelerations u'.

    Returns
    -------
    acc_x, acc_z : numpy.ndarray
        [m/s^2] per row.
    """
    S = model.native.output_slots("sensor")
    names = model.coordinate_names
    # one entry per speed in order (row_<axis>_<coordinate>): a slice, so
    # that einsum sums as it always did, to the last bit
    return tuple(np.einsum("ij,ij->i", sensor[:, S[f"row_{axis}_{names[0]}"]:
                                              S[f"row_{axis}_{names[-1]}"] + 1], udot)
                 + sensor[:, S[f"bias_{axis}"]] for axis in "xz")


def signal_columns(model, times, Y, inputs, q_guess, sensors=None) -> dict:
    """The output signals of a run at its sample times.

    Parameters
    ----------
    model : ~bikemodels.braking.model.BrakingModel
        The model.
    times : numpy.ndarray
        Sample times [s] (0 the start of braking).
    Y : numpy.ndarray
        Reduced states at them.
    inputs : callable
        An :func:`input_function`.
    q_guess : numpy.ndarray
        One warm start, or one per row (see :func:`full_states`).
    sensors : ~bikemodels.braking.sensors.SensorSpec, optional
        The instruments; default ``SensorSpec()``.

    Returns
    -------
    dict
        Column name -> array, in SI units (:data:`UNITS`; what each is:
        :data:`DESCRIPTIONS`), the instruments' readings included.
    """
    nat, p = model.native, model.p
    r = inputs.rows(times)
    q, u, x, udot = full_states(model, Y, r, q_guess)
    T = nat.output_slots("tyres")
    P = nat.output_slots("points")
    S = nat.output_slots("sensor")
    tyres = nat.evaluate_rows("tyres", q, u, p, x=x, r=r)
    pts = nat.evaluate_rows("points", q, u, p, x=x, r=r)
    sensor = nat.evaluate_rows("sensor", q, u, p, x=x, r=r)
    # the sensor rows of the dependent coordinates: u' there is not the state
    # derivative's (full_states leaves it 0) but the constrained accelerations'
    dependent = [model.coordinate_names[k] for k in nat.manifest["dependent_speeds"]]
    if np.any(sensor[:, [S[f"row_{axis}_{c}"] for axis in "xz" for c in dependent]]):
        udot, _ = nat.accelerations(q, u, p, r, x)
    E = nat.output_slots("energy")
    energy = nat.evaluate_rows("energy", q, u, p, x=x, r=r)[:, E["energy"]]
    H = nat.output_slots("holonomic")
    closures = [H[name] for name in nat.manifest["constraints"]["holonomic"]]
    closure = np.max(np.abs(nat.evaluate_rows("holonomic", q, u, p, x=x, r=r)[:, closures]),
                     axis=1)
    acc_x, acc_z = frame_accelerations(model, sensor, udot)
    i = model.index
    R0 = model.parameters.values["R0"]
    e = model.parameters.values["e_contact"]
    omega_f = u[:, i("pitch")] + u[:, i("theta_F")]
    vx_f = tyres[:, T["front_vx"]]
    deflection_f = tyres[:, T["front_deflection"]]
    re_f = R0 - (deflection_f + np.sqrt(deflection_f ** 2 + e * e)) / 2
    with np.errstate(invalid="ignore", divide="ignore"):
        slip = np.where(np.abs(vx_f) > 0.1, (vx_f - omega_f * re_f) / np.abs(vx_f), np.nan)
    t_front, t_rear = model.brake_torques(q, u, r[:, 0], r[:, 1])
    x_brake = np.interp(0.0, times, q[:, i("x")]) if times[0] <= 0 else q[0, i("x")]
    body = body_signals(model, q, u, tyres, T)
    readings = _sensors.sensor_readings(
        model, sensors if sensors is not None else _sensors.SensorSpec(),
        _sensors.instrument_rows(model, times, q, u, acc_x, acc_z, r[:, :2]))
    return {
        "time": times,
        "vehicle_speed": body["vehicle_speed"],
        "front_wheel_speed": body["front_wheel_speed"],
        "rear_wheel_speed": body["rear_wheel_speed"],
        "front_brake_slip": slip,
        "pitch": body["pitch"],
        "pitch_rate": body["pitch_rate"],
        "rear_lift_height": body["rear_lift_height"],
        "fork_deflection": body["fork_deflection"],
        "sensor_acceleration": acc_x,
        "sensor_pitch_rate": u[:, i("pitch")],
        "deceleration": com_deceleration(model, tyres, T, pts, P),
        "front_load": body["front_load"], "rear_load": body["rear_load"],
        "front_fx": tyres[:, T["front_fx"]], "rear_fx": tyres[:, T["rear_fx"]],
        "front_pressure": r[:, 0], "rear_pressure": r[:, 1],
        "front_brake_torque": t_front, "rear_brake_torque": t_rear,
        "com_behind_front_contact": pts[:, P["front_hub_x"]] - pts[:, P["com_x"]],
        "com_height": pts[:, P["com_z"]],
        "closure_residual": closure,
        "energy": energy,
        "distance": q[:, i("x")] - x_brake,
        **readings,
    }


def event_report(model, found, columns, inputs, q_guess) -> dict:
    """The run's events from the located ones and the signal columns.

    Parameters
    ----------
    model : ~bikemodels.braking.model.BrakingModel
        The model.
    found : list of tuple
        (name, time, reduced state) of each located event, by time.
    columns : dict
        The signal columns (name -> array: a pandas column access deep-copies
        the frame's attrs, the units, ~0.1 ms each).
    inputs : callable
        An :func:`input_function`.
    q_guess : numpy.ndarray
        A warm start of the projection.

    Returns
    -------
    dict
        ``front_lockup``, ``rear_liftoff``, ``rear_landing`` and ``nose_over``:
        each None or a dict with its ``time`` [s], ``speed`` [m/s] and, for
        lift-off, the ``deceleration`` [m/s^2], for landing the
        ``peak_height`` [m] in between.
    """
    out = {"front_lockup": None, "rear_liftoff": None, "rear_landing": None, "nose_over": None}
    nat, p = model.native, model.p
    i_ux = model.state_names.index("u_x")
    i_x, i_uz = model.state_names.index("x"), model.state_names.index("u_z")

    def rising_off_the_road(y):
        """The rear hub (x, z) moving away from the road under it: its normal
        speed u_z - slope u_x > 0 (a wheel lifting on a downhill profile
        still descends)."""
        slope = float(model.road.at(y[i_x])[1]) if model.road is not None else 0.0
        return y[i_uz] - slope * y[i_ux] > 0

    lifts, lands = [], []
    for name, t, y in found:
        if name == "front_lock" and out["front_lockup"] is None and t >= 0:
            out["front_lockup"] = {"time": t, "speed": float(y[i_ux])}
        elif name == "rear_contact":
            (lifts if rising_off_the_road(y) else lands).append((t, y))
        elif name == "nose_over" and out["nose_over"] is None:
            out["nose_over"] = {"time": t, "speed": float(y[i_ux])}
    if lifts:
        t, y = lifts[0]
        _, q, u, _ = nat.state_derivative(y, p, inputs(t), q_guess)
        x = y[len(y) - model.n_x:]
        tyres = nat.evaluate("tyres", q=q, u=u, x=x, p=p)
        pts = nat.evaluate("points", q=q, u=u, x=x, p=p)
        out["rear_liftoff"] = {"time": t,
                               "deceleration": float(com_deceleration(
                                   model, tyres, nat.output_slots("tyres"), pts,
                                   nat.output_slots("points"))),
                               "speed": float(y[i_ux])}
        after = [(tl, yl) for tl, yl in lands if tl > t]
        if after:
            tl, yl = after[0]
            window = (columns["time"] >= t) & (columns["time"] <= tl)
            peak = columns["rear_lift_height"][window].max()
            out["rear_landing"] = {"time": tl, "peak_height": float(peak),
                                   "speed": float(yl[i_ux])}
    return out


def com_deceleration(model, tyres, tyre_slots, points, point_slots):
    """The combined centre of mass's deceleration along the road frame's x
    (positive braking), from Newton: -(x components of the tyre forces) / m
    + g sin(slope).

    Gravity in that frame is g (-sin slope, -cos slope)
    (codegen/braking_ebike.py; slope > 0 uphill), so an uphill road
    decelerates. Under a road profile of local slope s (dz/dx) a tyre pushes
    Fx along the tangent (1, s) / sqrt(1 + s^2) and Fz along (-s, 1): its x
    component is Fx / sqrt(1 + s^2) - s Fz.

    Parameters
    ----------
    model : ~bikemodels.braking.model.BrakingModel
        The model.
    tyres : numpy.ndarray
        Rows (or one row) of the generated ``tyres`` output.
    tyre_slots : dict
        Its output slots.
    points : numpy.ndarray
        Rows (or one row) of the generated ``points`` output.
    point_slots : dict
        Its output slots.

    Returns
    -------
    float or numpy.ndarray
        Deceleration [m/s^2] per row.
    """
    v = model.parameters.values
    tyres, points = np.asarray(tyres), np.asarray(points)
    force_x = 0.0
    for wheel in ("rear", "front"):
        fx, fz = tyres[..., tyre_slots[f"{wheel}_fx"]], tyres[..., tyre_slots[f"{wheel}_fz"]]
        slope = (model.road.at(points[..., point_slots[f"{wheel}_hub_x"]])[1]
                 if model.road is not None else 0.0)
        force_x = force_x + fx / np.sqrt(1.0 + slope * slope) - slope * fz
    return -force_x / model.total_mass + v["g"] * math.sin(v["slope"])


def summary(eq, columns) -> dict:
    """The run's key numbers.

    Parameters
    ----------
    eq : ~bikemodels.braking.model.Equilibrium
        The static equilibrium.
    columns : dict
        The signal columns (name -> array).

    Returns
    -------
    dict
        Over the braking phase (time >= 0): ``stopping_distance`` [m],
        ``final_speed`` [m/s], ``peak_deceleration`` [m/s^2],
        ``peak_pitch_rate`` [rad/s], ``peak_rear_lift_height`` [m]; and from
        the equilibrium ``total_mass`` [kg], ``com_height``,
        ``com_to_front_contact`` [m], ``static_front_load``,
        ``static_rear_load`` [N], ``nose_over_deceleration_quasi_static``
        [m/s^2].
    """
    braking = columns["time"] >= 0

    def last(name):
        return float(columns[name][braking][-1])

    def peak(name, absolute=False):
        values = columns[name][braking]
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
