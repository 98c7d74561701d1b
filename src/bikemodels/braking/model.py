"""The braking model with its native solver: loops, static equilibrium, signals.

    >>> from bikemodels.braking import BrakingModel
    >>> model = BrakingModel.for_rider("test_rider", grip="good")
    >>> eq = model.static_equilibrium()        # computed, not waited for
    >>> eq.wheel_loads, eq.com_height, eq.com_to_front_contact

Coordinates and speeds follow the generated model (``coordinate_names``;
codegen/braking_ebike.py documents each). The reduced state the integrators
carry is [independent coordinates, independent speeds].
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize

from .._native import braking_ebike as _native
from ..errors import BikemodelsError, ParameterError
from .parameters import BrakingParameters, assemble
from .road import RoadProfile

FAST_EQUILIBRIUM = True  # Levenberg-Marquardt first (False: the bounded trust region only)

# Absolute tolerances per state: a speed error du held for SPEED_TIME moves a
# coordinate by du SPEED_TIME, so speeds get atol / SPEED_TIME (the same
# position error as the coordinates' atol). 10 ms: the fastest modes the run
# resolves (tyre, fork, rider joints, tens of Hz). Coordinates and the tyres'
# transient slips keep atol. At atol 1e-8 this halves CVODE's steps in the
# lock-up run (the rider's joint rates near zero were held to 1e-8 rad/s);
# bench/bench_braking.py measures it against the scalar atol.
SPEED_TIME = 0.01  # s
# Calls of the fixed-step plant one difference Jacobian may serve (BrakingPlant).
JACOBIAN_REUSE = 8
# Steepest road under a hub where steady_rolling starts: its state (the body
# at rest relative to the road) needs a level road; at 5.6 m/s a slope of
# 1e-3 compresses a tyre at 5.6 mm/s, 6 N of tyre damping against ~800 N.
LEVEL_START_SLOPE = 1e-3


def absolute_tolerances(model: BrakingModel, atol: float) -> np.ndarray:
    """atol per entry of the reduced state [q_ind, u_ind, x] (see SPEED_TIME)."""
    nq, nu = len(model.ind_q), len(model.ind_u)
    out = np.full(nq + nu + model.n_x, float(atol))
    out[nq:nq + nu] = atol / SPEED_TIME
    return out


@dataclass
class Equilibrium:
    """Static equilibrium at standstill (or the same state rolling at a speed)."""

    q: np.ndarray
    u: np.ndarray
    wheel_loads: tuple  # (rear, front) [N]
    total_mass: float  # kg
    com_height: float  # m above the road
    com_to_front_contact: float  # m, horizontal, COM behind the front contact
    com_to_rear_contact: float  # m, COM ahead of the rear contact
    fork_sag: float  # m
    tyre_deflections: tuple  # (rear, front) [m]
    closure_residual: float  # largest |closure| [m or rad]

    @property
    def wheelbase(self):
        return self.com_to_front_contact + self.com_to_rear_contact

    @property
    def nose_over_deceleration(self):
        """Quasi-static rear lift-off deceleration g c / h [m/s^2] (level road)."""
        return 9.81 * self.com_to_front_contact / self.com_height


class BrakingModel:
    """One parameter set of the braking model with its native solver."""

    def __init__(self, parameters: BrakingParameters, road: RoadProfile | None = None):
        self.parameters = parameters
        # The road belongs to the model, like its grip and gradient: the static
        # equilibrium, every run and the plant see the same road.
        if road is not None and not isinstance(road, RoadProfile):
            raise ParameterError("road", "must be a RoadProfile (road.bump, "
                                 "RoadProfile.from_points, road.read_road_csv) or None")
        self.road = road
        self.native = _native.NativeModel(None if road is None else {"road": road.table()})
        man = self.native.manifest
        self.parameter_names = [d["name"] for d in man["parameters"]]
        self.coordinate_names = [d["name"] for d in man["coordinates"]]
        self.speed_names = [d["name"] for d in man["speeds"]]
        self.p = parameters.to_array(self.parameter_names)
        self.n = len(self.coordinate_names)
        self.ind_q = self.native.independent_coordinates
        self.ind_u = self.native.independent_speeds
        self.state_names = ([self.coordinate_names[i] for i in self.ind_q]
                            + [self.speed_names[i] for i in self.ind_u])
        self._i = {name: k for k, name in enumerate(self.coordinate_names)}
        self._pv = parameters.values
        self.n_x = self.native.n_x
        self.total_mass = float(self.native.evaluate(
            "points", q=np.zeros(self.n), p=self.p)[8])  # total mass [kg]
        self.state_names = list(self.native.state_names)
        self._static = None  # (bytes of p, standstill coordinates)

    @classmethod
    def for_rider(cls, rider="test_rider", grip="good", frame=None, road=None, **kwargs):
        return cls(assemble(rider, frame=frame, grip=grip, **kwargs), road=road)

    def index(self, name):
        return self._i[name]

    # -- loops ---------------------------------------------------------
    def closure_residuals(self, q):
        """All six closures: hand x, z, foot x, z [m], hand and foot angle [rad]."""
        return self.native.evaluate("holonomic", q=q, p=self.p)[:6]

    def close_loops(self, q, tol=1e-13, maxit=50):
        """q with shoulder, elbow, wrist, hip, knee, ankle solved from the six closures."""
        try:
            return self.native.project(q, self.p, tol=tol, maxit=maxit)
        except ValueError as exc:
            raise BikemodelsError(f"the rider's loops do not close here: {exc}") from None

    # -- states -------------------------------------------------------
    def rest_posture(self):
        """Coordinates of the relaxed posture on the unloaded bike (springs at rest)."""
        q = np.zeros(self.n)
        q[self._i["z"]] = self._pv["R0"]
        for joint in ("spine", "neck", "shoulder", "elbow", "wrist", "hip", "knee", "ankle"):
            q[self._i[joint]] = self._pv[f"rest_{joint}"]
        return self.close_loops(q)

    def reduced(self, q, u, x=None):
        x = np.zeros(self.n_x) if x is None else np.asarray(x)
        return np.concatenate([np.asarray(q)[self.ind_q], np.asarray(u)[self.ind_u], x])

    def full_speeds(self, q, u_independent_values):
        u = np.zeros(self.n)
        u[self.ind_u] = u_independent_values
        return self.native.dependent_speeds(q, u, self.p)

    def static_equilibrium(self, speed=0.0) -> Equilibrium:
        """Static equilibrium at standstill, solved (Newton on the accelerations);
        ``speed`` > 0 returns the same configuration rolling at that speed.

        Solved once per parameter vector: the coordinates are kept with the
        bytes of ``self.p`` they were solved for (a changed p solves again)."""
        key = self.p.tobytes()
        if self._static is None or self._static[0] != key:
            self._static = (key, self._solve_static())
        q = self._static[1].copy()
        u = np.zeros(self.n)
        if speed:
            q, u = self.rolling_state(q, speed)
        return self._equilibrium(q, u)

    def _solve_static(self):
        # the free coordinates; their accelerations are the residual
        unknown = [self._i[k] for k in ("z", "pitch", "fork", "seat_x", "seat_z", "spine",
                                        "neck")]
        q0 = self.rest_posture()
        q0[self._i["z"]] = self._pv["R0"] - 0.003 + (self.road.at(0.0)[0] if self.road else 0.0)
        q0[self._i["fork"]] = 0.01
        q0[self._i["seat_z"]] = -0.01
        zero_u = np.zeros(self.n)
        state = {"q": q0}

        def residual(x):
            q = state["q"].copy()
            q[unknown] = x
            q = self.close_loops(q)
            state["q"] = q
            udot, _ = self.native.accelerations(q, zero_u, self.p)
            return udot[unknown]

        # Newton (trust region, bounded) on the accelerations from the rest
        # posture; if that fails, the minimum of the potential energy (u = 0
        # leaves only conservative forces) as a start, then Newton again.
        x0 = q0[unknown]
        lo = x0 + np.array([-0.03, -0.2, -0.01, -0.06, -0.08, -0.6, -0.6])
        hi = x0 + np.array([0.01, 0.2, 0.08, 0.06, 0.04, 0.6, 0.6])

        def potential(x):
            q = state["q"].copy()
            q[unknown] = x
            try:
                q = self.close_loops(q)
            except BikemodelsError:
                return 1e9
            state["q"] = q
            return self.native.evaluate("energy", q=q, u=zero_u, p=self.p)[0]

        def newton(start):
            return least_squares(residual, start, xtol=1e-15, ftol=1e-15, gtol=1e-15,
                                 bounds=(lo, hi), method="trf", x_scale=0.01)

        # First MINPACK's Levenberg-Marquardt (unbounded), kept when it
        # converges inside the bounds: the same root as the bounded trust
        # region (to 3e-13 in q for all seven riders) in about half the time
        # (tried and dropped: plain and damped Newton, which stall from the
        # rest posture). The trust region stays the fallback.
        ok = False
        if FAST_EQUILIBRIUM:
            try:
                sol = least_squares(residual, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15,
                                    method="lm", x_scale=0.01)
                ok = (np.max(np.abs(sol.fun)) < 1e-10 and np.all(sol.x >= lo)
                      and np.all(sol.x <= hi))
            except BikemodelsError:
                ok = False
        if not ok:
            state["q"] = q0.copy()
            try:
                sol = newton(x0)
                ok = np.max(np.abs(sol.fun)) < 1e-6
            except BikemodelsError:
                ok = False
        if not ok:
            state["q"] = q0.copy()
            first = minimize(potential, x0, method="L-BFGS-B", bounds=list(zip(lo, hi)),
                             options={"ftol": 1e-15, "gtol": 1e-10, "maxiter": 2000})
            sol = newton(first.x)
        q = state["q"].copy()
        q[unknown] = sol.x
        q = self.close_loops(q)
        udot, _ = self.native.accelerations(q, zero_u, self.p)
        if np.max(np.abs(udot[unknown])) > 1e-6:
            raise BikemodelsError(f"no static equilibrium found (largest acceleration "
                                  f"{np.max(np.abs(udot[unknown])):.3g})")
        return q

    def rolling_state(self, q, speed):
        """Speeds for rolling at ``speed`` [m/s] without slip in configuration q."""
        tyres = self.native.evaluate("tyres", q=q, u=np.zeros(self.n), p=self.p).reshape(2, 7)
        e = self._pv["e_contact"]
        pos = [(d + math.sqrt(d * d + e * e)) / 2 for d in tyres[:, 3]]
        radius = [self._pv["R0"] - x for x in pos]
        ui = np.zeros(len(self.ind_u))
        names = [self.speed_names[i] for i in self.ind_u]
        ui[names.index("u_x")] = speed
        ui[names.index("u_theta_R")] = speed / radius[0]
        ui[names.index("u_theta_F")] = speed / radius[1]
        return q, self.full_speeds(q, ui)

    def road_max_step(self, speed):
        """Longest variable step [s] on this model's road at ``speed`` [m/s]: a
        hub crosses at most one piece of the profile per step, so the step
        that reaches a bump sees it coming (0: no road, no limit). Stepping
        from a long steady roll straight onto a bump failed CVODE's corrector
        on undamped runs (tests/test_braking_road.py)."""
        if self.road is None or len(self.road.x) < 2 or not speed > 0:
            return 0.0
        return float(np.min(np.diff(self.road.x)) / speed)

    def _check_level_start(self, q):
        """steady_rolling's state exists where nothing depends on x: a road
        profile must be level under both hubs there (a gradient: ``slope``)."""
        if self.road is None:
            return
        pts = self.native.evaluate("points", q=q, u=np.zeros(self.n), p=self.p)
        for wheel, x in (("rear", pts[2]), ("front", pts[4])):
            slope = float(self.road.at(x)[1])
            if abs(slope) > LEVEL_START_SLOPE:
                raise ParameterError(
                    "road", f"must be level under both wheels where the bike starts rolling: "
                            f"slope {slope:.3g} under the {wheel} hub at x = {x:.3f} m (at most "
                            f"{LEVEL_START_SLOPE:g}); begin the profile with a level run-in, or "
                            f"give a constant gradient as the slope parameter")

    def steady_rolling(self, q, speed, p_front=0.0, p_rear=0.0, T_drive=0.0, tol=1e-12):
        """Reduced state rolling steadily at ``speed`` [m/s] near configuration q.

        ``rolling_state`` spins the wheels without slip and leaves the tyres'
        transient slips at 0, so the rolling-resistance moments (and any brake
        or drive torque) first decelerate the wheels until the slip forces
        balance them, and those forces then pitch the body: a start transient
        that rings in the lightly damped wheel-spin / tyre-slip modes (tens of
        Hz) for tens of ms. Here the state of steady rolling is solved
        instead (Newton on finite differences): the bike decelerates (or
        accelerates) as a whole under the resulting force, every coordinate
        of the body relative to the road is at rest (accelerations of the
        independent speeds but u_x zero), every transient slip is steady
        (kappa' rate 0) and every contact's slip speed Vsx is constant (the
        wheels decelerate with the bike). Unknowns: the body coordinates
        (from q, the static equilibrium), the wheel spins and the slips.
        Returns (y, q, u): the reduced state, full coordinates and speeds.
        """
        self._check_level_start(q)
        q, u = self.rolling_state(q, speed)
        y = self.reduced(q, u)
        nq, nu = len(self.ind_q), len(self.ind_u)
        names = self.state_names
        fixed = {"x", "theta_R", "theta_F", "u_x"}  # free, or given by speed
        speeds = [k for k in range(nq, nq + nu) if names[k] not in fixed]
        spins = [names.index(k) for k in ("u_theta_R", "u_theta_F")]
        body_speeds = [k for k in speeds if k not in spins]  # stay 0
        unknown = ([k for k in range(nq) if names[k] not in fixed] + spins
                   + list(range(nq + nu, len(y))))
        r = np.array([p_front, p_rear, T_drive], float)
        nat, p = self.native, self.p
        guess = {"q": q}

        def residual(z):
            yy = y.copy()
            yy[unknown] = z
            ydot, qq, uu, _ = nat.state_derivative(yy, p, r, guess["q"])
            guess["q"] = qq
            x = yy[nq + nu:]
            udot, _ = nat.accelerations(qq, uu, p, r, x)
            # The tyres output is linear in u; at u' its Vsx entries are the
            # rates of the slip speeds (the body is at rest relative to the
            # road: only x moves, and nothing depends on x).
            rates = nat.evaluate("tyres", q=qq, u=udot, x=x, p=p).reshape(2, 7)[:, 5]
            return np.concatenate([ydot[body_speeds], ydot[nq + nu:], rates])

        z = y[unknown].copy()
        step = np.where(np.isin(unknown, spins), 1e-6,
                        np.where(np.array(unknown) >= nq + nu, 1e-9, 1e-8))
        try:
            # chord Newton: one difference Jacobian (the problem is nearly
            # linear: slip forces of a few N), then iterations on it
            f = residual(z)
            J = np.column_stack([(residual(z + h * e) - f) / h
                                 for h, e in zip(step, np.eye(len(z)))])
            # scaled least squares: a tyre without slip forces (LMUX = 0)
            # leaves its slip undetermined (min-norm: unchanged)
            rows = np.maximum(np.max(np.abs(J * step), axis=1), 1e-300)
            scaled = np.linalg.pinv(J * step / rows[:, None], rcond=1e-10)
            for _ in range(20):
                dz = -step * (scaled @ (f / rows))
                z = z + dz
                if np.all(np.abs(dz) <= tol * (1 + np.abs(z))):
                    break
                f = residual(z)
        except BikemodelsError:
            raise
        except ValueError as exc:  # the native solver: loops that do not close
            raise BikemodelsError(f"steady rolling at {speed} m/s: {exc}") from None
        y[unknown] = z
        _, q, u, _ = nat.state_derivative(y, p, r, guess["q"])
        return y, q, u

    def _equilibrium(self, q, u):
        tyres = self.native.evaluate("tyres", q=q, u=u, p=self.p).reshape(2, 7)
        pts = self.native.evaluate("points", q=q, u=u, p=self.p)
        com_x, com_z, rx, rz, fx, fz, _, _, mass = pts
        return Equilibrium(q, u, (float(tyres[0, 0]), float(tyres[1, 0])), float(mass),
                           float(com_z), float(fx - com_x), float(com_x - rx),
                           float(q[self._i["fork"]]), (float(tyres[0, 3]), float(tyres[1, 3])),
                           float(np.max(np.abs(self.closure_residuals(q)))))

    # -- brake ---------------------------------------------------------
    def brake_torques(self, q, u, p_front, p_rear):
        """Front and rear brake torques [N m] (positive opposing forward rolling),
        from the generated ``brakes`` output; q, u rows, pressures [Pa] per row."""
        q, u = np.atleast_2d(q), np.atleast_2d(u)
        r = np.zeros((q.shape[0], 3))
        r[:, 0], r[:, 1] = p_front, p_rear
        out = self.native.evaluate_rows("brakes", q, u, self.p, x=np.zeros((q.shape[0], self.n_x)),
                                        r=r)
        return out[:, 0], out[:, 1]

    def energy(self, q, u, x=None):
        return float(self.native.evaluate("energy", q=q, u=u, p=self.p, x=x)[0])

    def export_fmu(self, path, fmi_version=3, *, speed=20 / 3.6, substeps=1, rtol=1e-3,
                   atol=1e-6, max_substeps=None, jacobian_reuse=JACOBIAN_REUSE):
        """Write the plant as an FMI co-simulation FMU (``fmi_version`` 3 or 2, no
        Python inside) starting as ``plant(speed, ...)`` [m/s]; see bikemodels.fmu.
        Returns the path."""
        from ..fmu.braking import export_braking

        return export_braking(self, path, fmi_version, speed=speed, substeps=substeps,
                              rtol=rtol, atol=atol, max_substeps=max_substeps,
                              jacobian_reuse=jacobian_reuse)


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
    Start it from ``BrakingModel.plant(speed)``."""

    def __init__(self, model: BrakingModel, y0, q0, substeps=1, rtol=1e-3, atol=1e-6,
                 max_substeps=None, jacobian_reuse=JACOBIAN_REUSE):
        self.model = model
        try:
            self.native_plant = _native.Plant(model.native, y0, model.p, q_guess=q0,
                                              substeps=substeps, rtol=rtol,
                                              atol=absolute_tolerances(model, atol),
                                              max_substeps=max_substeps,
                                              jacobian_reuse=jacobian_reuse)
        except (TypeError, ValueError) as exc:
            raise BikemodelsError(f"plant: {exc}") from None

    @property
    def t(self):
        return self.native_plant.t

    def step(self, dt, p_front=0.0, p_rear=0.0, T_drive=0.0) -> dict:
        for name, value in (("dt", dt), ("p_front", p_front), ("p_rear", p_rear)):
            if not math.isfinite(value) or value < 0 or (name == "dt" and value == 0):
                raise BikemodelsError(f"plant step: {name} must be "
                                      f"{'positive' if name == 'dt' else 'non-negative'}, "
                                      f"got {value!r}")
        try:
            self.native_plant.step(dt, [p_front, p_rear, T_drive])
        except ValueError as exc:
            raise BikemodelsError(f"plant step: {exc}") from None
        return self.outputs()

    def run(self, dt, steps, controller, user=None):
        """Close the loop with a compiled controller (``bikemodels._native.
        braking_ebike.CONTROLLER`` prototype; see ``Plant.run``): before each
        step it reads t, y, q, u (``model.index(name)`` gives the q and u
        entries; speeds in u, wheel speed (u[pitch] + u[theta_F]) R0) and
        writes r = [p_front, p_rear, T_drive] (Pa, Pa, N m; pressures not
        negative). Returns a DataFrame: time, the outputs of ``outputs()``
        at each row, and the inputs held from that row on (the last row's
        are NaN)."""
        import pandas as pd
        m = self.model
        q_start = self.native_plant.q  # the first row's: a close warm start for the chain
        try:
            times, Y, R = self.native_plant.run(dt, steps, controller, user,
                                                r_min=[0.0, 0.0, -math.inf])
        except BikemodelsError:  # names the input already
            raise
        except (TypeError, ValueError) as exc:
            raise BikemodelsError(f"plant run: {exc}") from None
        inputs = np.vstack([R, np.full((1, R.shape[1]), np.nan)])
        held = np.vstack([R, self.native_plant.r[None, :]])  # the last row: the inputs now
        _, q, u, _ = m.native.state_derivative(Y, m.p, held, q_start, chain=True)
        table = self._output_rows(times, q, u, Y[:, Y.shape[1] - m.n_x:])
        table.update(p_front=inputs[:, 0], p_rear=inputs[:, 1], T_drive=inputs[:, 2])
        return pd.DataFrame(table)

    def outputs(self) -> dict:
        pl = self.native_plant
        y = pl.y
        rows = self._output_rows(np.array([pl.t]), pl.q[None, :], pl.u[None, :],
                                 y[None, len(y) - self.model.n_x:])
        return {key: float(value[0]) for key, value in rows.items()}

    def _output_rows(self, times, q, u, x) -> dict:
        """The plant's outputs at rows of full q, u and first-order states x."""
        m = self.model
        tyres = m.native.evaluate_rows("tyres", q, u, m.p, x=np.ascontiguousarray(x))
        R0, i = m.parameters.values["R0"], m.index
        return {
            "time": times, "vehicle_speed": u[:, i("x")],
            "front_wheel_speed": (u[:, i("pitch")] + u[:, i("theta_F")]) * R0,
            "rear_wheel_speed": (u[:, i("pitch")] + u[:, i("theta_R")]) * R0,
            "pitch": q[:, i("pitch")], "pitch_rate": u[:, i("pitch")],
            "fork_deflection": q[:, i("fork")],
            "rear_lift_height": np.maximum(-tyres[:, 3], 0.0),
            "front_load": tyres[:, 7], "rear_load": tyres[:, 0],
        }


def _plant(self, speed, substeps=1, rtol=1e-3, atol=1e-6, max_substeps=None,
           jacobian_reuse=JACOBIAN_REUSE) -> BrakingPlant:
    """A fixed-step plant started rolling steadily at ``speed`` [m/s] (``steady_rolling``
    from the static equilibrium); the step control as in :class:`BrakingPlant`."""
    eq = self.static_equilibrium()
    y, q, _ = self.steady_rolling(eq.q, speed)
    return BrakingPlant(self, y, q, substeps, rtol, atol, max_substeps, jacobian_reuse)


BrakingModel.plant = _plant
