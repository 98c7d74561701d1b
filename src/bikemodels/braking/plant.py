"""The braking model as a fixed-step plant for model-in-the-loop use.

Start it from ``BrakingModel.plant(speed)``; this module does not import the
model (the model imports it).
"""
from __future__ import annotations

import numbers
import threading
from contextlib import contextmanager

import numpy as np

from .._native import braking_ebike as _native
from ..errors import BikemodelsError, ConcurrentUseError, ParameterError
from .inputs import MAX_PRESSURE
from .limits import MAX_DRIVE_TORQUE, MAX_PLANT_STEP, MIN_PLANT_STEP, check_input, check_inputs
from .sensors import Instruments, instrument_rows
from .signals import body_signals, frame_accelerations
from .tolerances import absolute_tolerances

# Calls of the fixed-step plant one difference Jacobian may serve.
JACOBIAN_REUSE = 8
# Most substeps of one call (and calls per Jacobian): the native Plant's bound.
MAX_SUBSTEPS = 1_000_000


class BrakingPlant:
    """Fixed-step plant for model-in-the-loop use: ``step(dt, p_front, p_rear,
    T_drive) -> outputs`` advances by linearly implicit ROS2 steps of the
    native machinery (``substeps`` per call): one difference Jacobian, one LU
    and two right-hand sides per substep, no iteration. A substep whose error
    estimate exceeds ``rtol`` / ``atol`` (per state as in the manoeuvre:
    speeds atol / SPEED_TIME) is redone at half the step with a new Jacobian,
    at most ``max_substeps`` per call (default 16 x substeps), so the cost of
    a step is bounded (``rtol=0``: fixed cost, no control). Without the
    control a step just off wheel lock can settle into a spurious cycle (the
    Jacobian, taken where the brake's atan law saturates, misses its
    stiffness). Under the control one Jacobian serves up to
    ``jacobian_reuse`` calls (ROS2 keeps order 2 with an old one; a substep
    it fails is redone with a new one before halving): through the lock-up
    manoeuvre that is the same answer to 1e-6 with 1.6-2.9 x fewer
    right-hand sides per call at 2-0.5 ms (bench/bench_braking.py).
    Start it from ``BrakingModel.plant(speed)``.

    Inputs are bounded as the CLI's (braking.limits: pressures up to
    inputs.MAX_PRESSURE, |T_drive| up to MAX_DRIVE_TORQUE, dt from
    MIN_PLANT_STEP to MAX_PLANT_STEP). One plant is one simulation: a call
    while another thread's call runs is refused (ConcurrentUseError, see
    the native Plant), the state and clock staying those of that call.

    With ``sensors`` (a braking.sensors.SensorSpec; SensorSpec() for the
    documented defaults) the outputs end with the instruments' readings.
    They are computed in C (braking.sensors: the FMU's instruments); with
    the accelerations and the generated sensor output they need at each
    step, a step costs 1.3-1.5x one without them (the default;
    bench/bench_sensors.py). Each row is read as
    the instruments read it before the controller acts: the IMU's acceleration
    and the pressure sensors see the inputs held over the step that ended at
    the row (at the start: zero). The instruments remember the rows they
    have read (pulse times, held samples, noise), so a loop of steps reads
    what ``run`` reads.

    Parameters
    ----------
    model : BrakingModel
        The model to step.
    y0 : array_like
        The starting state (independent coordinates, speeds, first-order
        states; SI units).
    q0 : array_like
        A guess of the full coordinates at the start (the constraint solve's
        warm start).
    substeps : int, optional
        ROS2 substeps per call, 1 to MAX_SUBSTEPS.
    rtol, atol : float, optional
        Tolerances of the step control (``rtol=0``: no control, fixed cost).
    max_substeps : int, optional
        Most substeps of one call (default 16 x ``substeps``).
    jacobian_reuse : int, optional
        Calls one difference Jacobian may serve under the control.
    sensors : SensorSpec, optional
        The instruments whose readings end the outputs (None: no readings).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``substeps``, ``max_substeps``, ``jacobian_reuse`` or
        ``sensors`` when out of range or of the wrong type.
    ~bikemodels.errors.BikemodelsError
        When the native plant refuses the start (the message says why).
    """

    def __init__(self, model, y0, q0, substeps=1, rtol=1e-3, atol=1e-6,
                 max_substeps=None, jacobian_reuse=JACOBIAN_REUSE, sensors=None):
        for name, value in (("substeps", substeps), ("max_substeps", max_substeps),
                            ("jacobian_reuse", jacobian_reuse)):
            if value is None and name == "max_substeps":  # the default: 16 x substeps
                continue
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) \
                    or not 1 <= value <= MAX_SUBSTEPS:
                raise ParameterError(name, f"must be an integer from 1 to {MAX_SUBSTEPS}, "
                                           f"got {value!r}")
        self.model = model
        self._in_use = threading.Lock()  # held by the running call (step + outputs, run)
        self._tyre_slots = model.native.output_slots("tyres")  # read at every step
        try:
            self.native_plant = _native.Plant(model.native, y0, model.p, q_guess=q0,
                                              substeps=substeps, rtol=rtol,
                                              atol=absolute_tolerances(model, atol),
                                              max_substeps=max_substeps,
                                              jacobian_reuse=jacobian_reuse)
        except (TypeError, ValueError) as exc:
            raise BikemodelsError(f"plant: {exc}") from None
        self._instruments = None if sensors is None else Instruments(model, sensors)
        # what the instruments read at every step: q, u entries, and the DAS
        # box's acceleration rows (one entry per speed) and biases in the
        # generated sensor output (signals.frame_accelerations)
        self._instrument_index = [model.index(name) for name in ("pitch", "theta_F", "theta_R")]
        slots, names = model.native.output_slots("sensor"), model.coordinate_names
        self._sensor_slots = [(slice(slots[f"row_{axis}_{names[0]}"],
                                     slots[f"row_{axis}_{names[-1]}"] + 1), slots[f"bias_{axis}"])
                              for axis in "xz"]
        self._readings = self._read_current()

    @property
    def t(self):
        """The plant's clock [s] (0 at the start)."""
        return self.native_plant.t

    def step(self, dt, p_front=0.0, p_rear=0.0, T_drive=0.0) -> dict:
        """Advance the plant by ``dt`` with the inputs held over the step.

        Parameters
        ----------
        dt : float
            The step [s], from MIN_PLANT_STEP to MAX_PLANT_STEP.
        p_front, p_rear : float, optional
            Brake line pressures [Pa], 0 to inputs.MAX_PRESSURE.
        T_drive : float, optional
            Drive torque at the rear wheel [N m], |T_drive| up to
            MAX_DRIVE_TORQUE.

        Returns
        -------
        dict
            The outputs at the end of the step, as ``outputs()``.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the input out of its range.
        ~bikemodels.errors.ConcurrentUseError
            While another thread's call on this plant runs.
        ~bikemodels.errors.BikemodelsError
            When the step fails within ``max_substeps`` (the plant keeps the
            state before it).
        """
        dt = check_input("dt", dt, MIN_PLANT_STEP, MAX_PLANT_STEP, "s")
        inputs = list(check_inputs(p_front, p_rear, T_drive))
        with self._claim("step"):
            try:
                self.native_plant.step(dt, inputs)
            except BikemodelsError:
                raise
            except ValueError as exc:  # most often the step, not the model: say so
                raise BikemodelsError(
                    f"plant step: {exc} (a step of {dt:g} s in at most "
                    f"{self.native_plant.max_substeps} substeps: a shorter dt or a larger "
                    f"max_substeps may pass; the plant keeps the state before it)") from None
            self._readings = self._read_current()
            return self._outputs()

    @contextmanager
    def _claim(self, what):
        """Hold the plant's lock for this call; ConcurrentUseError if another
        thread's call holds it (refused rather than waited for: see the class)."""
        if not self._in_use.acquire(blocking=False):
            raise ConcurrentUseError(f"plant {what}: the plant is in use by another thread's "
                                     "call; one plant is one simulation: give each thread its "
                                     "own plant, or serialise the calls")
        try:
            yield
        finally:
            self._in_use.release()

    def run(self, dt, steps, controller, user=None):
        """Close the loop with a compiled controller (``bikemodels._native.
        braking_ebike.CONTROLLER`` prototype; see ``Plant.run``): before each
        step it reads t, y, q, u (``model.index(name)`` gives the q and u
        entries; speeds in u, wheel speed (u[pitch] + u[theta_F]) R0) and
        writes r = [p_front, p_rear, T_drive] (Pa, Pa, N m; pressures not
        negative).

        Parameters
        ----------
        dt : float
            The step [s], from MIN_PLANT_STEP to MAX_PLANT_STEP.
        steps : int
            Steps to take, 1 to ``MAX_RUN_STEPS`` of the native module.
        controller : capsule
            The compiled controller (a C function pointer of the CONTROLLER
            prototype).
        user : capsule, optional
            The controller's own data pointer, passed through.

        Returns
        -------
        pandas.DataFrame
            One row per step and the start: time [s], the outputs of
            ``outputs()`` at each row, and the inputs held from that row on
            (the last row's are NaN).

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``dt`` or ``steps`` when out of range.
        ~bikemodels.errors.ConcurrentUseError
            While another thread's call on this plant runs.
        ~bikemodels.errors.BikemodelsError
            When a step fails or the controller is refused (the message says
            which).
        """
        import pandas as pd
        dt = check_input("dt", dt, MIN_PLANT_STEP, MAX_PLANT_STEP, "s")
        if isinstance(steps, bool) or not isinstance(steps, numbers.Integral) \
                or not 1 <= steps <= _native.MAX_RUN_STEPS:
            raise ParameterError("steps", f"must be an integer from 1 to "
                                          f"{_native.MAX_RUN_STEPS}, got {steps!r}")
        with self._claim("run"):
            return self._run(pd, dt, steps, controller, user)

    def _run(self, pd, dt, steps, controller, user):
        m = self.model
        q_start = self.native_plant.q  # the first row's: a close warm start for the chain
        r_start = self.native_plant.r  # held up to the first row
        try:
            times, Y, R = self.native_plant.run(
                dt, steps, controller, user, r_min=[0.0, 0.0, -MAX_DRIVE_TORQUE],
                r_max=[MAX_PRESSURE, MAX_PRESSURE, MAX_DRIVE_TORQUE])
        except BikemodelsError:  # names the input already
            raise
        except (TypeError, ValueError) as exc:
            raise BikemodelsError(f"plant run: {exc}") from None
        inputs = np.vstack([R, np.full((1, R.shape[1]), np.nan)])
        held = np.vstack([R, self.native_plant.r[None, :]])  # the last row: the inputs now
        _, q, u, _ = m.native.state_derivative(Y, m.p, held, q_start, chain=True)
        x = Y[:, Y.shape[1] - m.n_x:]
        table = self._output_rows(times, q, u, x)
        # the instruments have read the first row (the state before the run)
        ended = np.vstack([r_start[None, :], R])  # held over the step ending at each row
        later = self._read_instruments(times[1:], q[1:], u[1:], x[1:], ended[1:]) \
            if self._instruments is not None else {}
        table.update({key: np.concatenate([[first], later[key]]) if later else np.array([first])
                      for key, first in self._readings.items()})
        self._readings = {key: float(table[key][-1]) for key in self._readings}
        table.update(p_front=inputs[:, 0], p_rear=inputs[:, 1], T_drive=inputs[:, 2])
        return pd.DataFrame(table)

    def outputs(self) -> dict:
        """The plant's outputs now: the body signals of ``braking.run`` (SI
        units, ``signals.UNITS``) and, with ``sensors``, the instruments'
        readings.

        Returns
        -------
        dict
            Output name -> float.

        Raises
        ------
        ~bikemodels.errors.ConcurrentUseError
            While another thread's call on this plant runs.
        """
        with self._claim("outputs"):
            return self._outputs()

    def _outputs(self) -> dict:
        pl = self.native_plant
        y = pl.y
        rows = self._output_rows(np.array([pl.t]), pl.q[None, :], pl.u[None, :],
                                 y[None, len(y) - self.model.n_x:])
        return {**{key: float(value[0]) for key, value in rows.items()}, **self._readings}

    def _read_current(self) -> dict:
        """The instruments' reading of the plant's state now (floats; {}
        without instruments), with the inputs held over the step that ended
        now."""
        if self._instruments is None:
            return {}
        m, pl = self.model, self.native_plant
        q, u, r, y = pl.q, pl.u, pl.r, pl.y
        x = y[len(y) - m.n_x:]
        udot, _ = m.native.accelerations(q, u, m.p, r, x)
        sensor = m.native.evaluate("sensor", q, u, r, m.p, x)
        (row_x, bias_x), (row_z, bias_z) = self._sensor_slots
        pitch, front, rear = self._instrument_index
        return self._instruments.read_row(
            pl.t, q[pitch], u[pitch], float(sensor[row_x] @ udot) + sensor[bias_x],
            float(sensor[row_z] @ udot) + sensor[bias_z], q[front], q[rear], u[front],
            u[rear], r[0], r[1])

    def _read_instruments(self, times, q, u, x, r) -> dict:
        """The instruments' next readings at rows of full q, u, x and the
        inputs r held over the step ending at each row ({} for no rows)."""
        if len(times) == 0:
            return {}
        m = self.model
        x, r = np.ascontiguousarray(x), np.ascontiguousarray(r)
        udot, _ = m.native.accelerations(q, u, m.p, r, x)
        sensor = m.native.evaluate_rows("sensor", q, u, m.p, x=x, r=r)
        acc_x, acc_z = frame_accelerations(m, sensor, np.atleast_2d(udot))
        return self._instruments.read(instrument_rows(m, times, q, u, acc_x, acc_z, r[:, :2]))

    def _output_rows(self, times, q, u, x) -> dict:
        """The plant's outputs at rows of full q, u and first-order states x."""
        m = self.model
        tyres = m.native.evaluate_rows("tyres", q, u, m.p, x=np.ascontiguousarray(x))
        return {"time": times, **body_signals(m, q, u, tyres, self._tyre_slots)}

