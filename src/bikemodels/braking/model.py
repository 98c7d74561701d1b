"""The braking model with its native solver: loops, static equilibrium, starts.

    >>> from bikemodels.braking import BrakingModel
    >>> model = BrakingModel.for_rider("test_rider", grip="good")
    >>> eq = model.static_equilibrium()        # computed, not waited for
    >>> eq.wheel_loads, eq.com_height, eq.com_to_front_contact

Coordinates and speeds follow the generated model (``coordinate_names``;
codegen/braking_ebike.py documents each). The reduced state the integrators
carry is [independent coordinates, independent speeds, the tyres' transient
slips]. Generated outputs are read by slot name (``native.output_slots``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize

from .._native import braking_ebike as _native
from ..errors import BikemodelsError, ParameterError
from .inputs import MAX_PRESSURE
from .limits import MAX_SPEED, check_input, check_inputs
from .parameters import BrakingParameters, assemble
from .plant import JACOBIAN_REUSE, BrakingPlant
from .road import RoadProfile
from .tolerances import absolute_tolerances

# Steepest road under a hub where steady_rolling starts: its state (the body
# at rest relative to the road) needs a level road; at 5.6 m/s a slope of
# 1e-3 compresses a tyre at 5.6 mm/s, 6 N of tyre damping against ~800 N.
LEVEL_START_SLOPE = 1e-3
# Longest acceleration to the target speed (Manoeuvre accelerate=True).
ACCELERATING_TIME_LIMIT = 60.0  # s


@dataclass
class Equilibrium:
    """Static equilibrium at standstill (or the same state rolling at a speed).

    Attributes
    ----------
    q : numpy.ndarray
        Full coordinates (``BrakingModel.coordinate_names``; m, rad).
    u : numpy.ndarray
        Full speeds (0 at standstill; m/s, rad/s).
    wheel_loads : tuple of float
        (rear, front) tyre vertical forces [N].
    total_mass : float
        Bicycle and rider [kg].
    com_height : float
        Combined centre of mass above the road [m].
    com_to_front_contact : float
        Its horizontal distance behind the front contact [m].
    com_to_rear_contact : float
        Its horizontal distance ahead of the rear contact [m].
    fork_sag : float
        Fork compression [m].
    tyre_deflections : tuple of float
        (rear, front) radial deflections [m].
    closure_residual : float
        Largest loop-closure residual [m or rad].
    g : float
        Gravitational acceleration of the parameters [m/s^2].
    slope : float
        Road gradient of the parameters [rad], positive uphill.
    """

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
    g: float  # gravitational acceleration of the parameters [m/s^2]
    slope: float = 0.0  # road gradient of the parameters [rad], positive uphill

    @property
    def wheelbase(self):
        """Distance between the contacts [m], com_to_front_contact + com_to_rear_contact."""
        return self.com_to_front_contact + self.com_to_rear_contact

    @property
    def nose_over_deceleration(self):
        """Quasi-static rear lift-off deceleration [m/s^2] along the road: the
        moment balance about the front contact with the rear unloaded,
        g cos(slope) c / h + g sin(slope) (c, h in road axes; g c / h on a
        level road). Uphill, gravity's share along the road decelerates
        without pitching, so more deceleration is needed to lift the rear."""
        return (self.g * math.cos(self.slope) * self.com_to_front_contact / self.com_height
                + self.g * math.sin(self.slope))


def _check_start_speed(speed):
    """A speed to start rolling at: in (0, MAX_SPEED] m/s (the CLI's 72 km/h)."""
    check_input("speed", speed, 0.0, MAX_SPEED, "m/s")
    if speed == 0:
        raise ParameterError("speed", f"must be above 0 m/s (rolling forwards), got {speed!r}")


class BrakingModel:
    """One parameter set of the braking model (Maier et al. 2017: bicycle,
    passive rider, brakes, tyres, road) with its native solver.

    Parameters
    ----------
    parameters : ~bikemodels.braking.parameters.BrakingParameters
        From :func:`~bikemodels.braking.parameters.assemble`.
    road : ~bikemodels.braking.road.RoadProfile, optional
        A road height profile; None is a flat road (of the parameters' slope).

    Attributes
    ----------
    coordinate_names : list of str
        The generated model's coordinates (m, rad).
    speed_names : list of str
        Its speeds (m/s, rad/s).
    state_names : list of str
        The reduced state the integrators carry.
    total_mass : float
        Bicycle and rider [kg].

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``parameters`` or ``road`` when of the wrong type, or the
        parameter slot the compiled model has and ``parameters`` lacks.
    """

    def __init__(self, parameters: BrakingParameters, road: RoadProfile | None = None):
        if not isinstance(parameters, BrakingParameters):
            raise ParameterError("parameters", f"must be BrakingParameters (assemble(...)), "
                                               f"got {type(parameters).__name__}")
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
        self.state_names = list(self.native.state_names)  # [q_ind, u_ind, x]
        self._i = {name: k for k, name in enumerate(self.coordinate_names)}
        self._pv = parameters.values
        self.n_x = self.native.n_x
        self.total_mass = self._total_mass()
        # (bytes of p, standstill coordinates, _static_signature there)
        self._static = None

    def _total_mass(self):
        points = self.native.evaluate("points", q=np.zeros(self.n), p=self.p)
        return float(points[self.native.output_slots("points")["total_mass"]])  # kg

    def set_parameters(self, parameters: BrakingParameters, equilibria_from=()):
        """Give the model another parameter set in place (the compiled model
        and the road stay): what a calibration's trials do instead of
        building a model each.

        The static equilibrium solved for the old set (or one another model
        of ``equilibria_from`` solved) is kept when the new set leaves its
        equations unchanged there: the standstill accelerations and the loop
        closures at the solved coordinates, and the rest posture the solve
        starts from, equal bit for bit (a damper, the brake hardware: they
        act through speeds and pressures, zero at standstill). Any other
        change (a spring, a mass, the geometry) solves it again at the next
        :meth:`static_equilibrium`. A model given new parameters is one
        thread's: give each thread its own.

        Parameters
        ----------
        parameters : ~bikemodels.braking.parameters.BrakingParameters
            The new set (for this compiled model: every slot set).
        equilibria_from : sequence of BrakingModel, optional
            Models on the same road whose solved equilibria are tried too,
            after this model's own (a calibration's threads take the trial
            point's from the model that ran it); only read.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``parameters`` when of the wrong type, or the slot it lacks;
            ``equilibria_from`` for a model on another road.
        """
        if not isinstance(parameters, BrakingParameters):
            raise ParameterError("parameters", f"must be BrakingParameters (assemble(...)), "
                                               f"got {type(parameters).__name__}")
        others = list(equilibria_from)
        if any(not isinstance(m, BrakingModel) or m.road is not self.road for m in others):
            raise ParameterError("equilibria_from", "must be BrakingModels on this model's road")
        p = parameters.to_array(self.parameter_names)
        key = p.tobytes()
        solved = [self._static] + [m._static for m in others]  # (key, q, signature) or None
        self.parameters, self._pv, self.p = parameters, parameters.values, p
        self.total_mass = self._total_mass()
        self._static = next(((key, q, signature) for old, q, signature
                             in filter(None, solved)
                             if old == key or self._static_signature(q) == signature), None)

    def _static_signature(self, q):
        """What the static solve sees at q: the standstill accelerations, the
        loop closures and the rest posture it starts from (bytes)."""
        udot, _ = self.native.accelerations(q, np.zeros(self.n), self.p)
        start = [self._pv[k] for k in self._START_KEYS]
        return np.concatenate([udot, self.closure_residuals(q), start]).tobytes()

    @classmethod
    def for_rider(cls, rider="test_rider", grip="good", frame=None, road=None, **kwargs):
        """The model of a rider on a frame, assembled.

        Parameters
        ----------
        rider : ~bikemodels.braking.riders.Rider or str, optional
            A rider or a shipped rider's name.
        grip : str, optional
            A road grip of :data:`bikemodels.tyre.GRIPS`.
        frame : ~bikemodels.braking.parameters.Frame, optional
            Default the test bike.
        road : ~bikemodels.braking.road.RoadProfile, optional
            A road height profile.
        **kwargs
            More arguments of :func:`~bikemodels.braking.parameters.assemble`
            (``g``, ``slope``, ``brake``, tyre files ...).

        Returns
        -------
        BrakingModel

        Raises
        ------
        ~bikemodels.errors.ParameterError
            As for :func:`~bikemodels.braking.parameters.assemble`.
        """
        return cls(assemble(rider, frame=frame, grip=grip, **kwargs), road=road)

    def index(self, name):
        """The position of a coordinate (and of its speed) in the full q and u.

        Parameters
        ----------
        name : str
            A coordinate name (``x``, ``pitch``, ``theta_F`` ...).

        Returns
        -------
        int

        Raises
        ------
        KeyError
            For an unknown name.
        """
        return self._i[name]

    # -- loops ---------------------------------------------------------
    def closure_residuals(self, q):
        """The rider's six loop closures at a configuration.

        Parameters
        ----------
        q : array_like
            Full coordinates.

        Returns
        -------
        numpy.ndarray
            Hand x, z, foot x, z [m], hand and foot angle [rad]: 0 where the loops
            close.
        """
        slots = self.native.output_slots("holonomic")
        closures = [slots[name] for name in self.native.manifest["constraints"]["holonomic"]]
        return self.native.evaluate("holonomic", q=q, p=self.p)[closures]

    def close_loops(self, q, tol=1e-13, maxit=50):
        """Solve the rider's joints from the six closures (Newton in C).

        Parameters
        ----------
        q : array_like
            Full coordinates; shoulder, elbow, wrist, hip, knee and ankle are
            solved, the others kept.
        tol : float, optional
            Tolerance of the closures.
        maxit : int, optional
            Most Newton iterations.

        Returns
        -------
        numpy.ndarray
            The closed coordinates.

        Raises
        ------
        ~bikemodels.errors.BikemodelsError
            If the loops do not close there.
        """
        try:
            return self.native.project(q, self.p, tol=tol, maxit=maxit)
        except ValueError as exc:
            raise BikemodelsError(f"the rider's loops do not close here: {exc}") from None

    # -- states -------------------------------------------------------
    def rest_posture(self):
        """Coordinates of the relaxed posture on the unloaded bike (springs at rest)."""
        q = np.zeros(self.n)
        q[self._i["z"]] = self._pv["R0"]
        for joint in self._REST_JOINTS:
            q[self._i[joint]] = self._pv[f"rest_{joint}"]
        return self.close_loops(q)

    def reduced(self, q, u, x=None):
        """The reduced state of a full state.

        Parameters
        ----------
        q, u : array_like
            Full coordinates and speeds.
        x : array_like, optional
            The tyres' transient slips; default 0.

        Returns
        -------
        numpy.ndarray
            [independent coordinates, independent speeds, x] (``state_names``).
        """
        x = np.zeros(self.n_x) if x is None else np.asarray(x)
        return np.concatenate([np.asarray(q)[self.ind_q], np.asarray(u)[self.ind_u], x])

    def full_speeds(self, q, u_independent_values):
        """All speeds from the independent ones at a configuration.

        Parameters
        ----------
        q : array_like
            Full coordinates (loops closed).
        u_independent_values : array_like
            The independent speeds, in the model's order.

        Returns
        -------
        numpy.ndarray
            Full speeds (m/s, rad/s), the dependent ones solved.
        """
        u = np.zeros(self.n)
        u[self.ind_u] = u_independent_values
        return self.native.dependent_speeds(q, u, self.p)

    def static_equilibrium(self, speed=0.0) -> Equilibrium:
        """The static equilibrium at standstill, solved (Newton on the
        accelerations), not waited for.

        Solved once per parameter vector: the coordinates are kept with the
        bytes of ``self.p`` they were solved for (a changed p solves again;
        :meth:`set_parameters` keeps them for a change that leaves the
        equilibrium's equations as they were).

        Parameters
        ----------
        speed : float, optional
            > 0 returns the same configuration rolling at that speed [m/s], in
            [0, MAX_SPEED].

        Returns
        -------
        Equilibrium

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``speed`` when out of range.
        ~bikemodels.errors.BikemodelsError
            If no static equilibrium is found.
        """
        check_input("speed", speed, 0.0, MAX_SPEED, "m/s")
        key = self.p.tobytes()
        if self._static is None or self._static[0] != key:
            q = self._solve_static()
            self._static = (key, q, self._static_signature(q))
        q = self._static[1].copy()
        u = np.zeros(self.n)
        if speed:
            q, u = self.rolling_state(q, speed)
        return self._equilibrium(q, u)

    def _solve_static(self, levenberg_marquardt_first=True):
        """Standstill coordinates; ``levenberg_marquardt_first=False`` skips the
        fast first try (below) for the bounded trust region's own root."""
        # the free coordinates; their accelerations are the residual
        unknown = [self._i[k] for k in self._UNKNOWN]
        q0 = self.rest_posture()
        q0[self._i["z"]] = self._pv["R0"] - 0.003 + (self.road.at(0.0)[0] if self.road else 0.0)
        q0[self._i["fork"]] = 0.01
        q0[self._i["seat_z"]] = -0.01
        zero_u = np.zeros(self.n)
        energy = self.native.output_slots("energy")["energy"]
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
            return self.native.evaluate("energy", q=q, u=zero_u, p=self.p)[energy]

        def newton(start):
            return least_squares(residual, start, xtol=1e-15, ftol=1e-15, gtol=1e-15,
                                 bounds=(lo, hi), method="trf", x_scale=0.01)

        # First MINPACK's Levenberg-Marquardt (unbounded), kept when it
        # converges inside the bounds: the same root as the bounded trust
        # region (to 3e-13 in q for all seven riders) in about half the time
        # (tried and dropped: plain and damped Newton, which stall from the
        # rest posture). The trust region stays the fallback.
        ok = False
        if levenberg_marquardt_first:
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
            raise self._no_equilibrium(sol.x, x0, lo, hi, np.max(np.abs(udot[unknown])))
        return q

    # The spring that holds each free coordinate of the static equilibrium
    # (frame, then passive-rider keys): the search ends at a bound of the
    # coordinate when that spring is too soft to carry the load there.
    _HELD_BY = {"z": ("k_tyre", "frame", "the tyres sink more than 3 cm"),
                "fork": ("k_fork", "frame", "the fork sinks beyond its search range (8 cm)"),
                "pitch": ("k_fork", "frame", "the frame pitches beyond 0.2 rad"),
                "seat_x": ("k_seat_x", "passive-rider", "the rider slides on the saddle "
                                                        "beyond 6 cm"),
                "seat_z": ("k_seat", "passive-rider", "the rider sinks into the saddle "
                                                      "beyond 8 cm"),
                "spine": ("k_spine", "passive-rider", "the torso bends beyond 0.6 rad"),
                "neck": ("k_neck", "passive-rider", "the head bends beyond 0.6 rad")}
    _UNKNOWN = ("z", "pitch", "fork", "seat_x", "seat_z", "spine", "neck")
    _REST_JOINTS = ("spine", "neck", "shoulder", "elbow", "wrist", "hip", "knee", "ankle")
    # the values rest_posture (the static solve's start) reads
    _START_KEYS = ("R0",) + tuple(f"rest_{joint}" for joint in _REST_JOINTS)

    def _no_equilibrium(self, x, x0, lo, hi, acceleration):
        """The failure as a ParameterError naming the parameter file's key
        whose spring cannot hold the coordinate that ran into its search
        bound (the one pushed farthest past its start, relative to its range);
        a BikemodelsError when none did."""
        span = hi - lo
        at_bound = (x - lo < 1e-6 * span) | (hi - x < 1e-6 * span)
        if not at_bound.any():
            return BikemodelsError(f"no static equilibrium found (largest acceleration "
                                   f"{acceleration:.3g})")
        moved = np.where(at_bound, np.abs(x - x0) / span, -1.0)
        coordinate = self._UNKNOWN[int(np.argmax(moved))]
        key, source, what = self._HELD_BY[coordinate]
        return ParameterError(key, f"no static equilibrium found: {what} ({key} = "
                                   f"{self._pv[key]:g} in the {source} file, largest "
                                   f"acceleration {acceleration:.3g}); give a stiffer {key}")

    def rolling_state(self, q, speed):
        """The speeds of rolling without slip in a configuration.

        Parameters
        ----------
        q : array_like
            Full coordinates.
        speed : float
            Forward speed [m/s].

        Returns
        -------
        q, u : numpy.ndarray
            The coordinates and the full speeds (wheel spins speed / rolling
            radius).
        """
        tyres = self.native.evaluate("tyres", q=q, u=np.zeros(self.n), p=self.p)
        slots = self.native.output_slots("tyres")
        e = self._pv["e_contact"]
        pos = [(d + math.sqrt(d * d + e * e)) / 2
               for d in tyres[[slots["rear_deflection"], slots["front_deflection"]]]]
        radius = [self._pv["R0"] - x for x in pos]
        ui = np.zeros(len(self.ind_u))
        names = [self.speed_names[i] for i in self.ind_u]
        ui[names.index("u_x")] = speed
        ui[names.index("u_theta_R")] = speed / radius[0]
        ui[names.index("u_theta_F")] = speed / radius[1]
        return q, self.full_speeds(q, ui)

    def road_max_step(self, speed):
        """The longest variable step on this model's road.

        A hub crosses at most one piece of the profile per step, so the step
        that reaches a bump sees it coming. Stepping from a long steady roll
        straight onto a bump failed CVODE's corrector on undamped runs
        (tests/braking/test_road.py).

        Parameters
        ----------
        speed : float
            Forward speed [m/s].

        Returns
        -------
        float
            Step [s]; 0 (no limit) without a road.
        """
        if self.road is None or len(self.road.x) < 2 or not speed > 0:
            return 0.0
        return float(np.min(np.diff(self.road.x)) / speed)

    def _check_level_start(self, q):
        """steady_rolling's state exists where nothing depends on x: a road
        profile must be level under both hubs there (a gradient: ``slope``)."""
        if self.road is None:
            return
        pts = self.native.evaluate("points", q=q, u=np.zeros(self.n), p=self.p)
        slots = self.native.output_slots("points")
        for wheel in ("rear", "front"):
            x = pts[slots[f"{wheel}_hub_x"]]
            slope = float(self.road.at(x)[1])
            if abs(slope) > LEVEL_START_SLOPE:
                raise ParameterError(
                    "road", f"must be level under both wheels where the bike starts rolling: "
                            f"slope {slope:.3g} under the {wheel} hub at x = {x:.3f} m (at most "
                            f"{LEVEL_START_SLOPE:g}); begin the profile with a level run-in, or "
                            f"give a constant gradient as the slope parameter")

    def steady_rolling(self, q, speed, p_front=0.0, p_rear=0.0, T_drive=0.0, tol=1e-12):
        """The reduced state rolling steadily at a speed near a configuration.

        ``rolling_state`` spins the wheels without slip and leaves the tyres'
        transient slips at 0, so the rolling-resistance moments (and any brake or
        drive torque) first decelerate the wheels until the slip forces balance
        them, and those forces then pitch the body: a start transient that rings
        in the lightly damped wheel-spin / tyre-slip modes (tens of Hz) for tens
        of ms. Here the state of steady rolling is solved instead (Newton on
        finite differences): the bike decelerates (or accelerates) as a whole
        under the resulting force, every coordinate of the body relative to the
        road is at rest (accelerations of the independent speeds but u_x zero),
        every transient slip is steady (kappa' rate 0) and every contact's slip
        speed Vsx is constant (the wheels decelerate with the bike). Unknowns:
        the body coordinates (from q, the static equilibrium), the wheel spins
        and the slips.

        Parameters
        ----------
        q : array_like
            Full coordinates near the state (the static equilibrium's).
        speed : float
            Forward speed [m/s], in (0, MAX_SPEED].
        p_front, p_rear : float, optional
            Brake line pressures held [Pa].
        T_drive : float, optional
            Drive torque on the rear wheel [N m].
        tol : float, optional
            Relative tolerance of the Newton steps.

        Returns
        -------
        y, q, u : numpy.ndarray
            The reduced state, full coordinates and speeds.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``speed`` or an input out of range, or ``road`` if the profile
            is not level under both hubs.
        ~bikemodels.errors.BikemodelsError
            If the loops do not close on the way.
        """
        _check_start_speed(speed)
        p_front, p_rear, T_drive = check_inputs(p_front, p_rear, T_drive, "steady rolling")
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
        tyre_slots = nat.output_slots("tyres")
        slip_speeds = [tyre_slots["rear_vsx"], tyre_slots["front_vsx"]]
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
            rates = nat.evaluate("tyres", q=qq, u=udot, x=x, p=p)[slip_speeds]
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
        nat = self.native
        tyres, T = nat.evaluate("tyres", q=q, u=u, p=self.p), nat.output_slots("tyres")
        pts, P = nat.evaluate("points", q=q, u=u, p=self.p), nat.output_slots("points")
        return Equilibrium(q, u, (float(tyres[T["rear_fz"]]), float(tyres[T["front_fz"]])),
                           float(pts[P["total_mass"]]), float(pts[P["com_z"]]),
                           float(pts[P["front_hub_x"]] - pts[P["com_x"]]),
                           float(pts[P["com_x"]] - pts[P["rear_hub_x"]]),
                           float(q[self._i["fork"]]),
                           (float(tyres[T["rear_deflection"]]),
                            float(tyres[T["front_deflection"]])),
                           float(np.max(np.abs(self.closure_residuals(q)))),
                           float(self.p[self.parameter_names.index("g")]),  # p: what was solved
                           float(self.p[self.parameter_names.index("slope")]))

    # -- brake ---------------------------------------------------------
    def brake_torques(self, q, u, p_front, p_rear):
        """Front and rear brake torques from the generated ``brakes`` output.

        Parameters
        ----------
        q, u : array_like
            Rows (or one row) of full coordinates and speeds.
        p_front, p_rear : float or array_like
            Brake line pressures [Pa] per row, in [0, MAX_PRESSURE].

        Returns
        -------
        front, rear : numpy.ndarray
            Torques [N m] per row, positive opposing forward rolling.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the pressure that is negative, too high or NaN.
        """
        q, u = np.atleast_2d(q), np.atleast_2d(u)
        r = np.zeros((q.shape[0], 3))
        r[:, 0], r[:, 1] = p_front, p_rear
        for name, column in (("p_front", r[:, 0]), ("p_rear", r[:, 1])):
            bad = column[~((column >= 0) & (column <= MAX_PRESSURE))]  # NaN fails both
            if bad.size:
                raise ParameterError(name, f"must lie in [0, {MAX_PRESSURE:g}] Pa, got {bad[0]!r}")
        out = self.native.evaluate_rows("brakes", q, u, self.p, x=np.zeros((q.shape[0], self.n_x)),
                                        r=r)
        slots = self.native.output_slots("brakes")
        return out[:, slots["front_torque"]], out[:, slots["rear_torque"]]

    def energy(self, q, u, x=None):
        """Kinetic plus potential energy (gravity and springs) of a state.

        Parameters
        ----------
        q, u : array_like
            Full coordinates and speeds.
        x : array_like, optional
            The tyres' transient slips.

        Returns
        -------
        float
            Energy [J].
        """
        out = self.native.evaluate("energy", q=q, u=u, p=self.p, x=x)
        return float(out[self.native.output_slots("energy")["energy"]])

    def export_fmu(self, path, fmi_version=3, *, speed=20 / 3.6, substeps=1, rtol=1e-3,
                   atol=1e-6, max_substeps=None, jacobian_reuse=JACOBIAN_REUSE, sensors=None):
        """Write the fixed-step plant as an FMI co-simulation FMU (no Python inside),
        starting as ``plant(speed, ...)``; see :mod:`bikemodels.fmu`.

        Parameters
        ----------
        path : str or os.PathLike
            The .fmu file to write.
        fmi_version : {3, 2}, optional
            FMI standard version of the archive.
        speed : float, optional
            Initial speed [m/s] (default 20 km/h).
        substeps, rtol, atol, max_substeps, jacobian_reuse : optional
            The plant's step control (see :class:`~bikemodels.braking.plant.BrakingPlant`).
        sensors : ~bikemodels.braking.sensors.SensorSpec, optional
            Start values of the FMU's sensor settings (default ``SensorSpec()``); its
            outputs end with the instruments' readings, as ``plant(speed, sensors=sensors)``'s.

        Returns
        -------
        pathlib.Path
            ``path``.

        Raises
        ------
        ~bikemodels.errors.BikemodelsError
            If an argument is out of range or the file cannot be written.
        """
        from ..fmu.braking import export_braking

        return export_braking(self, path, fmi_version, speed=speed, substeps=substeps,
                              rtol=rtol, atol=atol, max_substeps=max_substeps,
                              jacobian_reuse=jacobian_reuse, sensors=sensors)

    # -- starts ----------------------------------------------------------
    def rolling_start(self, speed):
        """The state of steady rolling from the static equilibrium
        (:meth:`steady_rolling`).

        Parameters
        ----------
        speed : float
            Forward speed [m/s], in (0, MAX_SPEED].

        Returns
        -------
        y, q : numpy.ndarray
            The reduced state and full coordinates.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            As for :meth:`steady_rolling`.
        """
        y, q, _ = self.steady_rolling(self.static_equilibrium().q, speed)
        return y, q

    def accelerated_start(self, speed, drive_torque, rtol, atol):
        """Accelerate from the static equilibrium by a drive torque on the rear wheel
        until a speed is reached (CVODE).

        Parameters
        ----------
        speed : float
            Target speed [m/s].
        drive_torque : float
            Drive torque [N m].
        rtol, atol : float
            Integrator tolerances (``atol`` per state as ``absolute_tolerances``).

        Returns
        -------
        y, q : numpy.ndarray
            The reduced state and full coordinates at the target speed.
        t : float
            The time it took [s].

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``speed`` if it is not reached within 60 s.
        ~bikemodels.errors.BikemodelsError
            If the integration fails.
        """
        eq = self.static_equilibrium()
        reach = self.native.event("state", "u_x", level=speed, direction=1, terminal=True,
                                  name="target_speed")
        try:
            _, info = self.native.integrate(
                self.reduced(eq.q, eq.u), [0.0, ACCELERATING_TIME_LIMIT], self.p,
                r=[0.0, 0.0, drive_torque], q_guess=eq.q, method="stiff", rtol=rtol,
                atol=absolute_tolerances(self, atol), events=[reach],
                max_step=self.road_max_step(speed))
        except ValueError as exc:
            raise BikemodelsError(f"accelerating: {exc}") from None
        if info["termination"] is None:
            raise ParameterError("speed", f"not reached within {ACCELERATING_TIME_LIMIT:g} s "
                                          f"at {drive_torque} N m")
        return info["y_stop"], info["q_stop"], info["t_stop"]

    def plant(self, speed, substeps=1, rtol=1e-3, atol=1e-6, max_substeps=None,
              jacobian_reuse=JACOBIAN_REUSE, sensors=None) -> BrakingPlant:
        """A fixed-step plant started rolling steadily at a speed (:meth:`steady_rolling`
        from the static equilibrium).

        Parameters
        ----------
        speed : float
            Initial speed [m/s], in (0, MAX_SPEED].
        substeps, rtol, atol, max_substeps, jacobian_reuse : optional
            The step control, as in :class:`~bikemodels.braking.plant.BrakingPlant`.
        sensors : ~bikemodels.braking.sensors.SensorSpec, optional
            The instruments whose readings ``outputs()`` includes; default none.

        Returns
        -------
        BrakingPlant

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``speed`` or a step-control setting out of range.
        """
        _check_start_speed(speed)
        y, q = self.rolling_start(speed)
        return BrakingPlant(self, y, q, substeps, rtol, atol, max_substeps, jacobian_reuse,
                            sensors)
