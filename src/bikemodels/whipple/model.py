"""The Whipple bicycle with crowned (toroidal) tyres: linear and nonlinear analysis.

    >>> from bikemodels.whipple import Whipple
    >>> bike = Whipple()                       # Meijaard 2007 benchmark, knife edges
    >>> mats = bike.with_crowns(rear=0.3).linear_matrices()
    >>> mats.M, mats.C1, mats.K0, mats.K2      # M q'' + v C1 q' + (g K0 + v^2 K2) q = f

Coordinates, speeds and their order are those of the generated model (see
``Whipple.coordinate_names``); speeds are coordinate rates. The reduced
state integrated in simulations is [independent coordinates, independent
speeds] = [x, y, yaw, roll, theta_R, steer, theta_F, u_roll, u_theta_R, u_steer].
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._native import whipple_toroidal as _native
from ..errors import BikemodelsError, ParameterError
from ..linearize import reduce_linear
from .parameters import WhippleParameters


@dataclass(frozen=True)
class LinearMatrices:
    """Meijaard et al. (2007) linear equations about upright straight running.

    M q'' + v C1 q' + (g K0 + v^2 K2) q = f, with q = [roll, steer] [rad], v the
    forward speed [m/s] and f the applied roll and steer torques [N m] (eq. 1 of
    Meijaard et al. 2007, whose axes and signs these follow).

    Attributes
    ----------
    M : numpy.ndarray
        2 x 2 mass matrix [kg m^2].
    C1 : numpy.ndarray
        2 x 2 damping-like matrix per unit speed [kg m].
    K0 : numpy.ndarray
        2 x 2 stiffness per unit gravity [kg m].
    K2 : numpy.ndarray
        2 x 2 stiffness per unit speed squared [kg].
    g : float
        Gravitational acceleration [m/s^2] the matrices were computed with.
    """

    M: np.ndarray
    C1: np.ndarray
    K0: np.ndarray
    K2: np.ndarray
    g: float

    def state_matrix(self, speed: float) -> np.ndarray:
        """The state matrix A of x' = A x at one forward speed.

        Parameters
        ----------
        speed : float
            Forward speed v [m/s].

        Returns
        -------
        numpy.ndarray
            4 x 4 matrix for x = [roll, steer, roll rate, steer rate] (rad, rad/s).

        Raises
        ------
        numpy.linalg.LinAlgError
            If M is singular (not for a physical parameter set).
        """
        K = self.g * self.K0 + speed ** 2 * self.K2
        Minv = np.linalg.inv(self.M)
        return np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -speed * Minv @ self.C1]])

    def to_dict(self):
        """The matrices as nested lists (JSON-ready).

        Returns
        -------
        dict
            Keys ``M``, ``C1``, ``K0``, ``K2`` (lists of rows) and ``g`` (float), in
            the units of the attributes.
        """
        return {"M": self.M.tolist(), "C1": self.C1.tolist(), "K0": self.K0.tolist(),
                "K2": self.K2.tolist(), "g": self.g}


# A simulation ends when the bicycle has fallen this far [rad] (default of
# ``Whipple.simulate(roll_limit=...)``): well before the wheel plane lies
# flat (pi/2), where the toroidal contact is undefined.
ROLL_LIMIT = 1.4


@dataclass(frozen=True)
class Termination:
    """Why a simulation ended before its duration: the event and its time [s]."""

    event: str
    time: float

    def __str__(self):
        return f"{self.event} at t = {self.time:.6g} s"


def _check_roll(roll, limit, what):
    if not (np.isfinite(roll) and abs(roll) < limit):
        raise ParameterError("roll", f"{what} must lie in (-{limit:g}, {limit:g}) rad, got {roll}")


class Whipple:
    """One parameter set of the Whipple bicycle with toroidal tyres, with its
    compiled solver.

    Parameters
    ----------
    parameters : WhippleParameters or dict, optional
        The bicycle; a dict is read with :meth:`WhippleParameters.from_dict`
        (SI units, Meijaard et al. 2007 names). Default: the Meijaard et al.
        (2007) benchmark with knife-edge tyres.

    Attributes
    ----------
    parameters : WhippleParameters
        The parameter set.
    coordinate_names : list of str
        The generated model's coordinates (m and rad).
    speed_names : list of str
        The generated model's speeds: the rates of the coordinates.
    state_names : list of str
        The reduced state integrated in simulations: independent coordinates,
        then independent speeds.

    Raises
    ------
    bikemodels.errors.ParameterError
        If a parameter is missing, not finite or outside its physical range.
    bikemodels.errors.BikemodelsError
        If the compiled model's parameter order differs from the package's
        (a stale build).
    """

    def __init__(self, parameters: WhippleParameters | dict | None = None):
        if parameters is None:
            parameters = WhippleParameters.benchmark()
        elif not isinstance(parameters, WhippleParameters):
            parameters = WhippleParameters.from_dict(dict(parameters))
        self.parameters = parameters
        self.native = _native.NativeModel()
        manifest = self.native.manifest
        names = [item["name"] for item in manifest["parameters"]]
        if tuple(names) != tuple(parameters.to_dict()):
            raise BikemodelsError("parameter order of the compiled model differs from "
                                  "bikemodels.whipple.parameters: rebuild the package")
        self.p = parameters.to_array()
        self.coordinate_names = [item["name"] for item in manifest["coordinates"]]
        self.speed_names = [item["name"] for item in manifest["speeds"]]
        self._ind_q = self.native.independent_coordinates
        self._ind_u = self.native.independent_speeds
        self.state_names = ([self.coordinate_names[i] for i in self._ind_q]
                            + [self.speed_names[i] for i in self._ind_u])

    def with_crowns(self, rear: float | None = None, front: float | None = None) -> "Whipple":
        """The same bicycle with other tyre crown radii.

        Parameters
        ----------
        rear, front : float, optional
            Crown (tyre cross-section) radius of the rear and front tyre [m], 0 for
            a knife edge; None keeps the current value.

        Returns
        -------
        Whipple
            A new model; this one is unchanged.

        Raises
        ------
        bikemodels.errors.ParameterError
            If a radius is not finite or outside [0, 100 x its wheel radius]
            (above the wheel radius the tyre is a barrel-shaped roller).
        """
        return Whipple(self.parameters.with_crowns(rear=rear, front=front))

    def _index(self, name):
        return self.coordinate_names.index(name)

    # -- linear analysis -------------------------------------------------
    def reduced_linear_system(self, speed: float):
        """All independent coordinates and speeds linearised about upright straight
        running at one speed (exact derivatives of the generated equations).

        Parameters
        ----------
        speed : float
            Forward speed [m/s].

        Returns
        -------
        bikemodels.linearize.ReducedLinearSystem
            Mass, damping and stiffness of the independent speeds and coordinates
            (see :func:`bikemodels.linearize.reduce_linear`).

        Raises
        ------
        bikemodels.errors.BikemodelsError
            If ``speed`` is not finite.
        """
        if not np.isfinite(speed):
            raise BikemodelsError(f"speed must be finite, got {speed}")
        raw = self.native.evaluate("linear", u=[float(speed)], p=self.p)
        return reduce_linear(self.native.manifest, raw)

    def linear_matrices(self) -> LinearMatrices:
        """M, C1, K0, K2 about upright straight running, for any crown radii.

        The equations are exactly polynomial in the speed (C linear, K
        quadratic), so two exact linearisations (v = 0 and v = 1 m/s) separate
        the terms without approximation.

        Returns
        -------
        LinearMatrices
            The Meijaard et al. (2007) matrices of q = [roll, steer].
        """
        roll, steer = self._index("roll"), self._index("steer")
        lat_u = [self._ind_u.index(roll), self._ind_u.index(steer)]
        lat_q = [self._ind_q.index(roll), self._ind_q.index(steer)]

        def lateral(v):
            red = self.reduced_linear_system(v)
            return (red.mass[np.ix_(lat_u, lat_u)], red.damping[np.ix_(lat_u, lat_u)],
                    red.stiffness[np.ix_(lat_u, lat_q)])

        M, _, K_at_0 = lateral(0.0)
        _, C_at_1, K_at_1 = lateral(1.0)
        g = self.parameters.g
        return LinearMatrices(M=M, C1=C_at_1, K0=K_at_0 / g, K2=K_at_1 - K_at_0, g=g)

    def stability(self, speeds=None):
        """Eigenvalues, labelled modes, weave and capsize speeds and self-stable ranges.

        See :func:`bikemodels.whipple.stability.analyse`.

        Parameters
        ----------
        speeds : array_like, optional
            Forward speeds [m/s], increasing; default 0-10 m/s in 1 cm/s steps.

        Returns
        -------
        bikemodels.whipple.stability.StabilityResult
            Eigenvalues [1/s] per speed, the mode of each, the weave and capsize
            speeds [m/s] (Meijaard et al. 2007 definitions) and the stable ranges.

        Raises
        ------
        bikemodels.errors.ParameterError
            If ``speeds`` is empty, not strictly increasing, too many or beyond
            +-100 m/s.
        """
        from . import stability  # here, not at the top: it loads scipy.optimize

        m = self.linear_matrices()
        return stability.analyse(m.M, m.C1, m.K0, m.K2, m.g, speeds)

    # -- nonlinear model -------------------------------------------------
    def upright_state(self, speed: float, roll: float = 0.0, steer: float = 0.0,
                      roll_rate: float = 0.0, steer_rate: float = 0.0):
        """A consistent full state (q, u) near upright running.

        The coordinates are projected onto the holonomic (contact) constraint and
        the dependent speeds solved from the nonholonomic ones, so the state can
        start a simulation.

        Parameters
        ----------
        speed : float
            Forward speed [m/s]; sets the rear wheel rate to -speed / rR (forward
            rolling).
        roll, steer : float, optional
            Initial roll and steer angles [rad]; ``roll`` within +-ROLL_LIMIT
            (1.4 rad).
        roll_rate, steer_rate : float, optional
            Initial roll and steer rates [rad/s].

        Returns
        -------
        q, u : numpy.ndarray
            Coordinates (``coordinate_names``; m and rad) and speeds
            (``speed_names``; m/s and rad/s).

        Raises
        ------
        bikemodels.errors.ParameterError
            Naming the argument that is not finite, or ``roll`` outside +-1.4 rad.
        """
        _check_roll(roll, ROLL_LIMIT, "the initial roll angle")
        for name, value in (("speed", speed), ("steer", steer), ("roll_rate", roll_rate),
                            ("steer_rate", steer_rate)):
            if not np.isfinite(value):
                raise ParameterError(name, f"must be finite, got {value}")
        q = np.zeros(len(self.coordinate_names))
        q[self._index("roll")], q[self._index("steer")] = roll, steer
        q = self.native.project(q, self.p)
        u = np.zeros_like(q)
        u[self._index("roll")], u[self._index("steer")] = roll_rate, steer_rate
        u[self._index("theta_R")] = -speed / self.parameters.rR
        u = self.native.dependent_speeds(q, u, self.p)
        return q, u

    def reduced_state(self, q, u):
        """The reduced state of a full state.

        Parameters
        ----------
        q, u : array_like
            Coordinates and speeds in ``coordinate_names`` / ``speed_names`` order.

        Returns
        -------
        numpy.ndarray
            [independent coordinates, independent speeds] (``state_names``).
        """
        return np.concatenate([np.asarray(q)[self._ind_q], np.asarray(u)[self._ind_u]])

    def accelerations(self, q, u, r=None):
        """The accelerations at a consistent state.

        Parameters
        ----------
        q, u : array_like
            Coordinates and speeds (``coordinate_names``, ``speed_names``).
        r : array_like, optional
            Applied torques [roll, steer, rear wheel] [N m]; default zero.

        Returns
        -------
        numpy.ndarray
            u' in ``speed_names`` order (m/s^2 and rad/s^2).
        """
        return self.native.accelerations(q, u, self.p, r)[0]

    def solve(self, q, u, r=None):
        """Accelerations and constraint forces at a consistent state.

        ``lam`` [N] holds the six multipliers of ``M u' = F + A^T lam``, in the
        manifest's constraint order: [rear normal, front normal, rear longitudinal,
        rear lateral, front longitudinal, front lateral] (the rows of h = contact
        heights, then the no-slip rows). They are the ground's forces on the tyres
        in the heading frame with Meijaard's axes (x forward, y right, z down), so a
        normal multiplier is the force along +z, *negative* when the ground pushes
        the wheel up: the benchmark at rest has lam[0] = -612.8 N and lam[1] =
        -309.3 N (their sum is -m g). :meth:`contact_forces` gives loads with the
        normal forces positive (+612.8 N and +309.3 N there).

        Parameters
        ----------
        q, u : array_like
            Coordinates and speeds (``coordinate_names``, ``speed_names``).
        r : array_like, optional
            Applied torques [roll, steer, rear wheel] [N m]; default zero.

        Returns
        -------
        u_dot : numpy.ndarray
            Accelerations in ``speed_names`` order (rates of ``coordinate_names``):
            m/s^2 for x, y, z and rad/s^2 for the angles.
        lam : numpy.ndarray
            The six constraint multipliers [N], as above.
        """
        return self.native.accelerations(q, u, self.p, r)

    def energy(self, q, u):
        """Total mechanical energy (kinetic plus gravitational potential).

        Parameters
        ----------
        q, u : array_like
            One state, or one state per row.

        Returns
        -------
        numpy.ndarray
            Energy [J] per state.
        """
        return self.native.evaluate_rows("energy", q, u, self.p)[:, 0]

    def contact_forces(self, lam) -> pd.DataFrame:
        """Ground forces on the tyres from the constraint multipliers of :meth:`solve`,
        in the heading frame.

        Parameters
        ----------
        lam : array_like
            Six multipliers [N], or one row of six per time.

        Returns
        -------
        pandas.DataFrame
            Columns ``rear_normal``, ``front_normal`` (positive when the ground
            pushes up), ``rear_longitudinal``, ``front_longitudinal`` (forward) and
            ``rear_lateral``, ``front_lateral`` (to the right) [N].
        """
        lam = np.atleast_2d(lam)
        return pd.DataFrame({
            "rear_normal": -lam[:, 0], "front_normal": -lam[:, 1],
            "rear_longitudinal": lam[:, 2], "rear_lateral": lam[:, 3],
            "front_longitudinal": lam[:, 4], "front_lateral": lam[:, 5],
        })

    def ode_function(self, r=None, q_guess=None):
        """The reduced right-hand side as a function for ``scipy.integrate.solve_ivp``.

        Parameters
        ----------
        r : array_like, optional
            Applied torques [roll, steer, rear wheel] [N m]; default zero.
        q_guess : array_like, optional
            Starting guess of the coordinate projection (the dependent coordinates).

        Returns
        -------
        callable
            ``f(t, y)`` -> y' for the reduced state ``y`` (``state_names``); its
            ``calls`` attribute counts the evaluations.
        """
        return self.native.ode_function(self.p, r, q_guess)

    def termination_events(self, roll_limit: float = ROLL_LIMIT, events=()):
        """The terminal events of :meth:`simulate`, as ``NativeModel.event`` dicts.

        A wheel's normal force falling to zero (the ground would have to pull:
        the rolling-contact model ends there), the roll angle passing
        +-roll_limit, and any user events.

        Parameters
        ----------
        roll_limit : float, optional
            Roll angle [rad] at which the bicycle counts as fallen (default 1.4).
        events : sequence, optional
            More events: dicts of keyword arguments or tuples of positional
            arguments of ``NativeModel.event``.

        Returns
        -------
        list of dict
            The events, built-in ones first.
        """
        ev = self.native.event
        out = [ev("multiplier", "rear_contact_height", direction=+1, terminal=True,
                  name="rear wheel normal force zero"),
               ev("multiplier", "front_contact_height", direction=+1, terminal=True,
                  name="front wheel normal force zero"),
               ev("state", "roll", roll_limit, +1, True, name=f"roll passed +{roll_limit:g} rad"),
               ev("state", "roll", -roll_limit, -1, True, name=f"roll passed -{roll_limit:g} rad")]
        for e in events:
            out.append(ev(**e) if isinstance(e, dict) else ev(*e))
        return out

    def export_fmu(self, path, fmi_version=3, *, speed: float = 5.0, roll: float = 0.0,
                   steer: float = 0.0, roll_rate: float = 0.0, steer_rate: float = 0.0,
                   substeps=1, rtol=1e-3, atol=1e-6, max_substeps=None, jacobian_reuse=1):
        """Write the fixed-step plant as an FMI co-simulation FMU (no Python inside).

        The FMU starts at ``upright_state(speed, roll, steer, roll_rate,
        steer_rate)``; its inputs are the roll, steer and rear-wheel torques
        [N m]. See :mod:`bikemodels.fmu`.

        Parameters
        ----------
        path : str or os.PathLike
            The .fmu file to write.
        fmi_version : {3, 2}, optional
            FMI standard version of the archive.
        speed, roll, steer, roll_rate, steer_rate : float, optional
            Initial state as in :meth:`upright_state` (m/s, rad, rad/s).
        substeps, rtol, atol, max_substeps, jacobian_reuse : optional
            Settings of the plant's step (see ``Plant.step``).

        Returns
        -------
        pathlib.Path
            ``path``.

        Raises
        ------
        bikemodels.errors.BikemodelsError
            If an argument is out of range or the file cannot be written.
        """
        from ..fmu.whipple import export_whipple

        return export_whipple(self, path, fmi_version, speed=speed, roll=roll, steer=steer,
                              roll_rate=roll_rate, steer_rate=steer_rate, substeps=substeps,
                              rtol=rtol, atol=atol, max_substeps=max_substeps,
                              jacobian_reuse=jacobian_reuse)

    def simulate(self, duration: float, q0=None, u0=None, *, speed: float = 5.0,
                 roll: float = 0.0, steer: float = 0.0, roll_rate: float = 0.0,
                 steer_rate: float = 0.0, r=None, t_eval=None, method: str = "native",
                 rtol: float = 1e-10, atol: float = 1e-12, roll_limit: float = ROLL_LIMIT,
                 events=()) -> "Simulation":
        """Integrate the full nonlinear model.

        ``method="native"`` runs the compiled Dormand-Prince 5(4) integrator
        (no Python per step), ``method="stiff"`` the compiled CVODE (BDF); any
        ``scipy.integrate.solve_ivp`` method name drives the same native
        right-hand side from scipy instead.

        The run ends early, at the instant the integrator locates, when a wheel's
        normal force reaches zero, the roll angle passes +-``roll_limit``, or a
        user event fires: ``Simulation.termination`` then names the event and its
        time (None when the whole duration ran), and the trajectory ends at that
        instant. Should the equations themselves fail first (a pose where the
        constraints are singular), the run ends at the last state reached, with a
        termination saying so.

        Parameters
        ----------
        duration : float
            Simulated time [s], positive.
        q0, u0 : array_like, optional
            Initial full state (consistent, see :meth:`upright_state`); if either
            is missing the state is built from the keyword arguments below.
        speed, roll, steer, roll_rate, steer_rate : float, optional
            Initial state as in :meth:`upright_state` (m/s, rad, rad/s).
        r : array_like, optional
            Constant applied torques [roll, steer, rear wheel] [N m].
        t_eval : array_like, optional
            Output times [s]; default every 10 ms.
        method : str, optional
            ``"native"`` (default), ``"stiff"`` or a ``solve_ivp`` method.
        rtol, atol : float, optional
            Integrator tolerances.
        roll_limit : float, optional
            Roll angle [rad] that ends the run, in (0, pi/2); default 1.4.
        events : sequence, optional
            User events (see :meth:`termination_events`).

        Returns
        -------
        Simulation
            States and derived outputs at each output time.

        Raises
        ------
        bikemodels.errors.BikemodelsError
            If ``duration`` is not a positive number, or a scipy integration fails.
        bikemodels.errors.ParameterError
            If ``roll_limit`` or the initial roll angle is out of range, or an
            initial value is not finite.
        """
        if not (np.isfinite(duration) and duration > 0):
            raise BikemodelsError(f"duration must be a positive number of seconds, got {duration}")
        if not (np.isfinite(roll_limit) and 0 < roll_limit < np.pi / 2):
            raise ParameterError("roll_limit", f"must lie in (0, pi/2) rad, got {roll_limit}")
        if q0 is None or u0 is None:
            _check_roll(roll, roll_limit, "the initial roll angle")
            q0, u0 = self.upright_state(speed, roll, steer, roll_rate, steer_rate)
        y0 = self.reduced_state(q0, u0)
        _check_roll(y0[self.state_names.index("roll")], roll_limit, "the initial roll angle")
        if t_eval is None:
            t_eval = np.linspace(0.0, duration, int(round(duration * 100)) + 1)
        t_eval = np.asarray(t_eval, dtype=float)
        terminal = self.termination_events(roll_limit, events)
        if method in ("native", "stiff"):
            y, info = self.native.integrate(y0, t_eval, self.p, r, q_guess=q0, rtol=rtol,
                                            atol=atol, method="dp5" if method == "native"
                                            else "stiff", events=terminal, partial=True)
            t_out, end = info["t"], info["termination"]
            # each row's own coordinates start its reconstruction: one guess
            # (q0) for all rows can miss a pose far from the start (a fall)
            q_rows = info["q_rows"]
            reached = True
            if info["failure"] is not None:  # the model itself ends (e.g. a singular pose)
                end = {"name": "solver stopped: " + info["failure"]["message"],
                       "time": info["failure"]["time"]}
                # the state it stopped at may be the singular pose itself: the
                # trajectory then ends at the last output row before it
                try:
                    self.native.state_derivative(info["y_stop"], self.p, r, q_guess=info["q_stop"])
                except _native.NativeModelError:
                    reached = False
            if reached and end is not None and (len(t_out) == 0 or end["time"] > t_out[-1]):
                t_out = np.append(t_out, end["time"])  # the trajectory ends at the event
                y = np.vstack([y, info["y_stop"]])
                q_rows = np.vstack([q_rows, info["q_stop"]])
            stop = None if end is None else Termination(end["name"], end["time"])
            return Simulation(self, t_out, y, r, q_rows if len(q_rows) else q0,
                              info["evaluations"], stop)
        from scipy.integrate import solve_ivp

        f = self.ode_function(r, q_guess=q0)
        sol = solve_ivp(f, (0.0, duration), y0, method=method, rtol=rtol, atol=atol,
                        t_eval=t_eval, events=self._scipy_events(terminal, r, q0))
        if sol.status < 0:
            raise BikemodelsError(f"integration failed: {sol.message}")
        t_out, y_out, stop = sol.t, sol.y.T, None
        if sol.status == 1:  # a terminal event
            k = next(i for i, times in enumerate(sol.t_events) if len(times))
            stop = Termination(terminal[k]["name"], float(sol.t_events[k][0]))
            if stop.time > (t_out[-1] if len(t_out) else -np.inf):
                t_out = np.append(t_out, stop.time)
                y_out = np.vstack([y_out, sol.y_events[k][0]])
        return Simulation(self, t_out, y_out, r, q0, f.calls, stop)

    def _scipy_events(self, terminal, r, q_guess):
        """solve_ivp event functions equal to the native ones (state, multiplier)."""
        def make(e):
            def g(t, y):
                if e["kind"] == "state":
                    return y[e["index"]] - e["level"]
                lam = self.native.state_derivative(y, self.p, r, q_guess=q_guess)[3]
                return lam[e["index"]] - e["level"]
            g.terminal, g.direction = e["terminal"], e["direction"]
            return g
        return [make(e) for e in terminal]


class Simulation:
    """Result of :meth:`Whipple.simulate`: states and derived outputs at each time.

    Attributes
    ----------
    t : numpy.ndarray
        Output times [s].
    y : numpy.ndarray
        Reduced state per time (``Whipple.state_names``).
    q : numpy.ndarray
        Full coordinates per time (``Whipple.coordinate_names``).
    u : numpy.ndarray
        Full speeds per time (``Whipple.speed_names``).
    lam : numpy.ndarray
        Constraint multipliers [N] per time (see :meth:`Whipple.solve`).
    calls : int
        Right-hand side evaluations the integration took.
    termination : Termination or None
        The event that ended the run early, None when the whole duration ran.
    """

    def __init__(self, bike: Whipple, t, y, r, q_guess, calls, termination=None):
        self.bike, self.t, self.y, self.calls = bike, np.asarray(t), np.asarray(y), calls
        # None: the whole duration ran; else a Termination (event name, time)
        self.termination = termination
        _, self.q, self.u, self.lam = bike.native.state_derivative(
            self.y, bike.p, r, q_guess=q_guess)
        self.q, self.u, self.lam = (np.atleast_2d(a) for a in (self.q, self.u, self.lam))

    def constraint_residuals(self) -> np.ndarray:
        """How well the trajectory keeps the wheels on the ground.

        Returns
        -------
        numpy.ndarray
            |h(q)| [m] of each holonomic (contact height) constraint per time, from
            the generated residual function.
        """
        n_hol = self.bike.native.manifest["sizes"]["n_hol"]
        return self.bike.native.evaluate_rows("holonomic", self.q, self.u,
                                              self.bike.p)[:, :n_hol]

    def energy(self) -> np.ndarray:
        """Total mechanical energy along the trajectory.

        Returns
        -------
        numpy.ndarray
            Energy [J] per output time (constant for an unforced run, to the
            integrator's tolerance).
        """
        return self.bike.energy(self.q, self.u)

    def to_dataframe(self) -> pd.DataFrame:
        """The trajectory as a table.

        Returns
        -------
        pandas.DataFrame
            ``time`` [s], every coordinate and speed (SI units), ``energy`` [J],
            ``residual_<constraint>`` [m] and the contact forces of
            :meth:`Whipple.contact_forces` [N], one row per output time.
        """
        cols = {"time": self.t}
        cols.update({name: self.q[:, i] for i, name in enumerate(self.bike.coordinate_names)})
        cols.update({name: self.u[:, i] for i, name in enumerate(self.bike.speed_names)})
        frame = pd.DataFrame(cols)
        frame["energy"] = self.energy()
        res = self.constraint_residuals()
        for k, name in enumerate(self.bike.native.manifest["constraints"]["holonomic"]):
            frame[f"residual_{name}"] = res[:, k]
        return pd.concat([frame, self.bike.contact_forces(self.lam)], axis=1)
