"""Choosing parameters (crown radii first) for self-stability: an NLP solved by IPOPT.

    >>> from bikemodels.whipple.optimize import optimize
    >>> res = optimize("min-weave-speed", {"rcR": (0, 0.3), "rcF": (0, 0.2)},
    ...                constraints=["capsize_speed>=6"])
    >>> res.status, res.optimum, res.weave_speed

Everything the solver sees is exact and smooth: M, C1, K0, K2 come from the
generated ``linear`` program as casadi expressions of all parameters
(:func:`bikemodels.casadi_functions.linear_matrices_function`); stability is
expressed by the Routh-Hurwitz conditions of the characteristic quartic
(:mod:`bikemodels.whipple.hurwitz`), so IPOPT gets exact first and second
derivatives from CasADi. Objectives (see :data:`OBJECTIVES`):

``min-weave-speed``
    the lowest weave speed: a speed variable v on the zero of Delta3 where it
    turns positive (the weave pair becomes stable), minimised.
``max-stable-range[:VMAX]``
    the widest self-stable speed interval inside [0, VMAX] (default 10 m/s):
    variables lo < hi and the Hurwitz conditions held at 9 speeds spread
    over [lo, hi]; hi - lo maximised.
``max-margin:V1:V2``
    the largest stability margin over the speed band: sigma with every root's
    real part <= -sigma, i.e. the shifted polynomial p(z - sigma) Hurwitz, at
    a set of speeds refined by exchange (the worst speed of a fine
    eigenvalue scan added until it agrees with sigma to 1e-6).

Constraints: ``capsize_speed>=X`` (a0 >= 0 at X/2 and X: no real root has
turned unstable by X; exact for the Whipple family, whose a0 is linear in
v^2 because K2's roll column is zero, and checked by the eigenvalue route
in general), ``capsize_speed<=X`` (a speed variable on the zero of a0),
``weave_speed<=X``, ``weave_speed>=X`` (bounds on the weave speed variable).

The problem is not convex (the weave speed exists only on part of the
parameter box, the margin is a min-max), so it is solved from several
starts: the box centre and the best points of a coarse grid of the box
scored by the exact numpy route (default 4 starts in all). Every optimum is
checked by the eigenvalue route (``stability.analyse``) before it is
returned.
"""
from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field

import numpy as np

from ..casadi_functions import linear_matrices_function
from ..errors import BikemodelsError
from . import hurwitz, stability
from .design_space import check_box, grid_points, linear_matrices_batch, parse_bounds
from .model import Whipple
from .parameters import WhippleParameters
from .stability_limits import MAX_SPEED

OBJECTIVES = ("min-weave-speed", "max-stable-range", "max-margin")
QUANTITIES = ("capsize_speed", "weave_speed")
RANGE_POINTS = 9  # speeds at which the stable interval's Hurwitz conditions are held
MARGIN_POINTS = 9  # initial speeds of the margin band (more added by exchange)
V_LOW = 0.01  # m/s: lowest speed variable (Delta3 / v^2 etc. are divided by v)


@dataclass(frozen=True)
class Objective:
    """What :func:`optimize` optimises (see the module docstring).

    Parameters
    ----------
    kind : str
        One of :data:`OBJECTIVES`.
    band : tuple of float, optional
        (VMAX,) for ``max-stable-range``, (V1, V2) for ``max-margin`` [m/s];
        empty for ``min-weave-speed``.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        For an unknown kind or a speed that is not finite or beyond
        ``stability.MAX_SPEED``.
    """
    kind: str
    band: tuple = ()  # (V1, V2) for max-margin, (VMAX,) for max-stable-range

    def __post_init__(self):  # made directly, not by parse: the same bounds
        if self.kind not in OBJECTIVES or not isinstance(self.band, tuple) or not all(
                isinstance(v, (int, float)) and math.isfinite(v) and abs(v) <= MAX_SPEED
                for v in self.band):
            raise BikemodelsError(f"objective {self.kind!r} {self.band!r}: one of "
                                  f"{', '.join(OBJECTIVES)} with finite speeds up to "
                                  f"{MAX_SPEED:g} m/s")

    @classmethod
    def parse(cls, text: str) -> "Objective":
        """An objective from its command-line form.

        Parameters
        ----------
        text : str
            ``min-weave-speed``, ``max-stable-range[:VMAX]`` (default VMAX 10 m/s)
            or ``max-margin:V1:V2`` (0 <= V1 < V2) [m/s].

        Returns
        -------
        Objective

        Raises
        ------
        ~bikemodels.errors.BikemodelsError
            Naming ``text`` when it is none of these forms.
        """
        kind, *rest = text.split(":")
        if kind not in OBJECTIVES:
            raise BikemodelsError(f"objective {text!r}: use min-weave-speed, "
                                  f"max-stable-range[:VMAX] or max-margin:V1:V2")
        try:
            nums = tuple(float(x) for x in rest)
        except ValueError:
            raise BikemodelsError(f"objective {text!r}: speeds must be numbers") from None
        if not all(math.isfinite(x) and abs(x) <= MAX_SPEED for x in nums):
            raise BikemodelsError(f"objective {text!r}: speeds must be finite, at most "
                                  f"{MAX_SPEED:g} m/s (stability.MAX_SPEED)")
        if kind == "min-weave-speed" and nums:
            raise BikemodelsError(f"objective {text!r}: min-weave-speed takes no speeds")
        if kind == "max-stable-range":
            nums = nums or (10.0,)
            if len(nums) != 1 or nums[0] <= V_LOW:
                raise BikemodelsError(f"objective {text!r}: use max-stable-range:VMAX, VMAX > {V_LOW}")
        if kind == "max-margin" and (len(nums) != 2 or not 0.0 <= nums[0] < nums[1]):
            raise BikemodelsError(f"objective {text!r}: use max-margin:V1:V2 with 0 <= V1 < V2")
        return cls(kind, nums)


@dataclass(frozen=True)
class Constraint:
    """A bound on a critical speed (Meijaard et al. 2007 definitions).

    Parameters
    ----------
    quantity : str
        ``capsize_speed`` or ``weave_speed``.
    sense : str
        ``">="`` or ``"<="``.
    value : float
        The speed [m/s], in (0, ``stability.MAX_SPEED``].

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        For any other quantity, sense or value.
    """
    quantity: str
    sense: str  # ">=" or "<="
    value: float

    def __post_init__(self):  # made directly, not by parse: the same bounds
        if self.quantity not in QUANTITIES or self.sense not in (">=", "<=") \
                or not isinstance(self.value, (int, float)) \
                or not (math.isfinite(self.value) and 0 < self.value <= MAX_SPEED):
            raise BikemodelsError(f"constraint {self.quantity!r} {self.sense!r} "
                                  f"{self.value!r}: one of {', '.join(QUANTITIES)}, >= or <=, "
                                  f"a speed in (0, {MAX_SPEED:g}] m/s")

    @classmethod
    def parse(cls, text: str) -> "Constraint":
        """A constraint from its command-line form.

        Parameters
        ----------
        text : str
            ``capsize_speed>=X``, ``capsize_speed<=X``, ``weave_speed>=X`` or
            ``weave_speed<=X``, X in m/s.

        Returns
        -------
        Constraint

        Raises
        ------
        ~bikemodels.errors.BikemodelsError
            Naming ``text`` when it is none of these, or X is not a positive
            speed up to ``stability.MAX_SPEED``.
        """
        m = re.fullmatch(r"\s*(\w+)\s*(>=|<=)\s*([-+0-9.eE]+)\s*", text)
        if not m or m.group(1) not in QUANTITIES:
            raise BikemodelsError(f"constraint {text!r}: use capsize_speed>=X, capsize_speed<=X, "
                                  f"weave_speed>=X or weave_speed<=X")
        try:
            value = float(m.group(3))
        except ValueError:
            raise BikemodelsError(f"constraint {text!r}: {m.group(3)!r} is not a number") from None
        if not (math.isfinite(value) and 0 < value <= MAX_SPEED):
            raise BikemodelsError(f"constraint {text!r}: the speed must be positive and at "
                                  f"most {MAX_SPEED:g} m/s (stability.MAX_SPEED)")
        return cls(m.group(1), m.group(2), value)

    def __str__(self):
        return f"{self.quantity}{self.sense}{self.value:g}"


@dataclass
class Start:
    """One IPOPT run of :func:`optimize`.

    Attributes
    ----------
    x0 : dict
        The starting point, ``{parameter: value}`` (SI units).
    status : str
        ``converged``, ``infeasible`` or ``failed``.
    reason : str
        IPOPT's return status.
    iterations : int
        IPOPT iterations (all exchange rounds of ``max-margin`` together).
    objective : float or None
        The objective reached, in the units of :attr:`OptimizationResult.objective`.
    seconds : float
        Wall time of the solve [s].
    """
    x0: dict
    status: str
    reason: str
    iterations: int
    objective: float | None
    seconds: float


@dataclass
class OptimizationResult:
    """The result of :func:`optimize`, checked by the eigenvalue route.

    Attributes
    ----------
    status : str
        ``converged``, ``infeasible`` or ``failed`` (of the reported start).
    reason : str
        IPOPT's return status of the reported start.
    objective_name : str
        The objective as parsed, e.g. ``max-margin:1.5:3``.
    optimum : dict
        ``{varied parameter: value}`` (SI units), inside the box.
    objective : float or None
        At the optimum, from the eigenvalue route: the weave speed [m/s], the
        stable range's width [m/s] or the margin [1/s]; None unless converged.
    weave_speed : float or None
        The eigenvalue route's weave speed at the optimum [m/s].
    capsize_speed : float or None
        The eigenvalue route's capsize speed at the optimum [m/s].
    stable_ranges : list of tuple
        Self-stable speed ranges at the optimum [m/s].
    multipliers : dict
        The active bounds and constraints with their Lagrange multipliers
        (casadi/IPOPT sign convention) and, for bounds, the sensitivity of the
        objective to the bound.
    starts : list of Start
        Every start that was solved.
    checks : dict
        How the result was checked (the NLP's value against the eigenvalue
        route, the check grid).
    parameters : ~bikemodels.whipple.parameters.WhippleParameters
        The full parameter set at the optimum.
    stability : ~bikemodels.whipple.stability.StabilityResult
        The eigenvalue analysis at the optimum.
    """
    status: str  # converged | infeasible | failed
    reason: str  # IPOPT's return status of the reported start
    objective_name: str
    optimum: dict  # varied parameter -> value
    objective: float | None
    weave_speed: float | None  # eigenvalue route at the optimum
    capsize_speed: float | None
    stable_ranges: list
    multipliers: dict
    starts: list = field(default_factory=list)
    checks: dict = field(default_factory=dict)
    parameters: WhippleParameters | None = None
    stability: object = None  # StabilityResult at the optimum

    def to_dict(self):
        """The result as plain data (JSON-ready; without the StabilityResult).

        Returns
        -------
        dict
            The attributes, the starts and checks under ``convergence``, the full
            parameter set under ``parameters``.
        """
        return {
            "status": self.status, "reason": self.reason, "objective_name": self.objective_name,
            "optimum": self.optimum, "objective": self.objective,
            "weave_speed": self.weave_speed, "capsize_speed": self.capsize_speed,
            "stable_ranges": [list(r) for r in self.stable_ranges],
            "multipliers": self.multipliers,
            "convergence": {"starts": [vars(s) for s in self.starts], **self.checks},
            "parameters": None if self.parameters is None else self.parameters.to_dict(),
        }


class _NLP:
    """The casadi problem for one objective, constraint set and parameter box."""

    def __init__(self, base, bounds, objective, constraints, max_iter):
        import casadi as ca

        self.ca, self.base, self.bounds = ca, base, bounds
        self.objective, self.constraints = objective, list(constraints)
        self.max_iter = max_iter
        self.names = list(bounds)
        all_names = list(base.to_dict())
        self.x = ca.SX.sym("x", len(self.names))
        p = ca.SX(base.to_array().reshape(-1, 1))
        for k, name in enumerate(self.names):
            p[all_names.index(name)] = self.x[k]
        mats = linear_matrices_function()(p=p)
        g = p[all_names.index("g")]
        P = hurwitz.polynomials(mats["M"], mats["C1"], mats["K0"], mats["K2"], g)
        self.P = P
        self.extra, self.extra_lb, self.extra_ub, self.extra_names = [], [], [], []
        self.g, self.g_lb, self.g_ub, self.g_names = [], [], [], []
        self.margin_speeds = []
        self._scales = {}
        self.f = self._build_objective()
        for con in self.constraints:
            self._add_constraint(con)

    # -- pieces ------------------------------------------------------------
    def _var(self, name, lb, ub):
        v = self.ca.SX.sym(name)
        self.extra.append(v)
        self.extra_lb.append(lb)
        self.extra_ub.append(ub)
        self.extra_names.append(name)
        return v

    def _scale(self, key, expr):
        """A fixed positive scale for a constraint: its magnitude at the box centre."""
        if key not in self._scales:
            centre = [0.5 * (lo + hi) for lo, hi in self.bounds.values()]
            # auxiliary variables (speeds, margin) at a typical 5 m/s / 0
            f = self.ca.Function("s", [self.x, *self.extra], [expr])
            extras = [0.0 if n == "margin" else 5.0 for n in self.extra_names]
            self._scales[key] = max(abs(float(f(centre, *extras))), 1e-12)
        return self._scales[key]

    def _cons(self, name, expr, lb, ub):
        self.g.append(expr)
        self.g_lb.append(lb)
        self.g_ub.append(ub)
        self.g_names.append(name)

    def _monic(self, v):
        """[a0, a1/v, a2, a3/v, Delta3/v^2] / (a4, a4, a4, a4, a4^3): all > 0 iff stable."""
        P, w = self.P, v * v
        a4 = P.a4
        return [(P.k0 + w * (P.k1 + w * P.k2)) / a4, (P.c10 + w * P.c11) / a4,
                (P.c20 + w * P.c21) / a4, P.c3 / a4, (P.d0 + w * (P.d1 + w * P.d2)) / a4 ** 3]

    def _scaled_monic(self, v, v_ref):
        ca = self.ca
        terms = self._monic(v)
        ref = self._monic(ca.SX(v_ref))
        return [t / self._scale(("hurwitz", k, round(v_ref, 6)), ca.fabs(r) + 1e-3 * ca.fabs(ref[1]))
                for k, (t, r) in enumerate(zip(terms, ref))]

    def _weave_variable(self):
        """v_w with Delta3(v_w) = 0, turning positive (the weave speed)."""
        if "weave_speed" in self.extra_names:
            return self.extra[self.extra_names.index("weave_speed")]
        P = self.P
        v = self._var("weave_speed", V_LOW, 100.0)
        w = v * v
        scale = self._scale("d", (self.ca.fabs(P.d0) + 25 * self.ca.fabs(P.d1)
                                  + 625 * self.ca.fabs(P.d2)))
        self._cons("weave crossing", (P.d0 + w * (P.d1 + w * P.d2)) / scale, 0.0, 0.0)
        self._cons("weave turns stable", w * (P.d1 + 2 * w * P.d2) / scale, 0.0, math.inf)
        # a complex pair on the imaginary axis, not two opposite real roots
        omega2 = hurwitz.weave_frequency_squared(P, w)
        self._cons("weave is a complex pair", omega2 / self._scale("omega", self.ca.fabs(omega2)
                                                                     + 1e-3), 1e-6, math.inf)
        return v

    def _build_objective(self):
        kind = self.objective.kind
        if kind == "min-weave-speed":
            return self._weave_variable()
        if kind == "max-stable-range":
            vmax = self.objective.band[0]
            lo, hi = self._var("range_low", V_LOW, vmax), self._var("range_high", V_LOW, vmax)
            self._cons("range order", hi - lo, 0.0, math.inf)
            for j, t in enumerate(np.linspace(0.0, 1.0, RANGE_POINTS)):
                v = lo + t * (hi - lo)
                for k, c in enumerate(self._scaled_monic(v, max(V_LOW, t * vmax))):
                    self._cons(f"stable at range point {j} ({k})", c, 0.0, math.inf)
            return -(hi - lo)
        self._var("margin", -100.0, 100.0)
        for v in np.linspace(*self.objective.band, MARGIN_POINTS):
            self.add_margin_speed(float(v))
        return -self.extra[self.extra_names.index("margin")]

    def add_margin_speed(self, v):
        sigma = self.extra[self.extra_names.index("margin")]
        P = self.P
        a = [c / P.a4 for c in hurwitz.coefficients(P, self.ca.SX(v))]
        b = hurwitz.shifted(a, sigma)
        conds = hurwitz.hurwitz_conditions(b)
        for k, c in enumerate(conds):
            scale = self._scale(("margin", k, round(v, 9)), self.ca.fabs(self.ca.substitute(
                c, sigma, self.ca.SX(0.0))) + 1.0)
            self._cons(f"margin at {v:.6g} m/s ({k})", c / scale, 0.0, math.inf)
        self.margin_speeds.append(v)

    def _add_constraint(self, con):
        P, X = self.P, con.value
        name = str(con)
        if con.quantity == "weave_speed":
            v = self._weave_variable()
            self._cons(name, (v - X) if con.sense == ">=" else (X - v), 0.0, math.inf)
            return
        if con.sense == ">=":
            # no real root turns unstable below X: a0 > 0 on the way there
            for t in (0.5, 1.0):
                w = (t * X) ** 2
                a0 = (P.k0 + w * (P.k1 + w * P.k2)) / P.a4
                self._cons(name if t == 1.0 else f"{name} (at {t * X:g} m/s)",
                           a0 / self._scale(("a0", t, X), self.ca.fabs(a0) + 1.0), 0.0, math.inf)
            return
        v = self._var("capsize_speed", V_LOW, X)
        w = v * v
        scale = self._scale("k", self.ca.fabs(P.k0) + 25 * self.ca.fabs(P.k1))
        self._cons(name, (P.k0 + w * (P.k1 + w * P.k2)) / scale, 0.0, 0.0)
        self._cons(f"{name} (turns unstable)", -w * (P.k1 + 2 * w * P.k2) / scale, 0.0, math.inf)
        disc = hurwitz.capsize_cubic_discriminant(P, w)
        self._cons(f"{name} (capsize root, weave complex)",
                   disc / self._scale(("cubic", X), self.ca.fabs(disc) + 1e-3), -math.inf, 0.0)

    # -- solve ---------------------------------------------------------------
    def solve(self, x0, extra0):
        ca = self.ca
        z = ca.vertcat(self.x, *self.extra)
        nlp = {"x": z, "f": self.f, "g": ca.vertcat(*self.g)}
        opts = {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes",
                                               "max_iter": self.max_iter, "tol": 1e-10,
                                               "bound_relax_factor": 0.0}}
        solver = ca.nlpsol("bikemodels_optimize", "ipopt", nlp, opts)
        lbx = [b[0] for b in self.bounds.values()] + self.extra_lb
        ubx = [b[1] for b in self.bounds.values()] + self.extra_ub
        z0 = np.clip(np.concatenate([x0, extra0]), lbx, ubx)
        t = time.perf_counter()
        sol = solver(x0=z0, lbx=lbx, ubx=ubx, lbg=self.g_lb, ubg=self.g_ub)
        seconds = time.perf_counter() - t
        stats = solver.stats()
        return sol, stats, seconds, (np.array(lbx), np.array(ubx))


def _status(stats):
    ret = stats.get("return_status", "unknown")
    if stats.get("success") or ret in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
        return "converged", ret
    if ret in ("Infeasible_Problem_Detected",):
        return "infeasible", ret
    return "failed", ret


def _coarse_scores(base, bounds, objective, constraints, per_axis):
    """Exact-route score (feasible first, then lower is better) on a coarse grid."""
    points = grid_points({name: np.linspace(lo, hi, per_axis) for name, (lo, hi) in bounds.items()})
    M, C1, K0, K2 = linear_matrices_batch(base, list(bounds), points)
    weave, capsize = hurwitz.critical_speeds(M, C1, K0, K2, base.g, v_max=100.0)
    feasible = np.ones(len(points), dtype=bool)
    for con in constraints:
        val = weave if con.quantity == "weave_speed" else np.where(np.isnan(capsize), np.inf, capsize)
        with np.errstate(invalid="ignore"):
            feasible &= (val >= con.value) if con.sense == ">=" else (val <= con.value)
    if objective.kind == "min-weave-speed":
        score = np.where(np.isnan(weave), np.inf, weave)
    elif objective.kind == "max-stable-range":
        ranges = hurwitz.stable_ranges_batch(M, C1, K0, K2, base.g, 0.0, objective.band[0])
        score = np.array([-max((hi - lo for lo, hi in r), default=0.0) for r in ranges])
    else:
        band = np.linspace(*objective.band, 101)
        score = np.array([stability.eigenvalues(M[i], C1[i], K0[i], K2[i], base.g, band).real.max()
                          for i in range(len(points))])
    return list(points), [(0 if f else 1, float(s)) for f, s in zip(feasible, score)]


def _initial_extras(nlp, x, base):
    """Starting values of the auxiliary variables at parameters x."""
    params = base.replace(**dict(zip(nlp.names, x)))
    m = Whipple(params).linear_matrices()
    args = (m.M, m.C1, m.K0, m.K2, m.g)
    P = hurwitz.polynomials(*args)
    out = []
    with np.errstate(divide="ignore", invalid="ignore"):  # no such speed: a default start
        for name in nlp.extra_names:
            out.append(_initial_extra(nlp, name, P, args))
    return np.array(out)


def _initial_extra(nlp, name, P, args):
    """Start of one auxiliary variable: its exact value at the start, or a default."""
    if name in ("weave_speed", "capsize_speed"):
        w = (hurwitz.weave_speed_squared if name == "weave_speed" else hurwitz.capsize_speed_squared)(P)
        return math.sqrt(w) if np.isfinite(w) and w > 0 else (4.0 if name == "weave_speed" else 5.0)
    if name in ("range_low", "range_high"):
        vmax = nlp.objective.band[0]
        ranges = hurwitz.stable_ranges(*args, 0.0, vmax)
        lo, hi = max(ranges, key=lambda r: r[1] - r[0]) if ranges else (0.5 * vmax, 0.5 * vmax)
        return lo if name == "range_low" else hi
    ev = stability.eigenvalues(*args, np.array(nlp.margin_speeds))  # margin
    return -float(ev.real.max())


def optimize(objective, vary, constraints=(), parameters: WhippleParameters | None = None,
             starts: int = 4, max_iter: int = 300, check_speeds=None) -> OptimizationResult:
    """Optimise the varied parameters for self-stability (IPOPT through CasADi).

    Solved from several starts (the box centre and the best points of a coarse
    grid of the box); the best converged start is reported, checked by the
    eigenvalue route (``stability.analyse``).

    Parameters
    ----------
    objective : str or Objective
        ``min-weave-speed``, ``max-stable-range[:VMAX]`` or ``max-margin:V1:V2``
        (speeds in m/s; see the module docstring).
    vary : dict or iterable of str
        The box: ``{'rcR': (0, 0.3), ...}`` or ``['rcR=0:0.3', ...]`` (SI
        units); see :func:`~bikemodels.whipple.design_space.parse_bounds`.
    constraints : iterable of str or Constraint, optional
        E.g. ``['capsize_speed>=6']``.
    parameters : ~bikemodels.whipple.parameters.WhippleParameters, optional
        The bicycle whose values the varied ones replace; default the
        Meijaard et al. (2007) benchmark.
    starts : int, optional
        Number of starts, at least 1.
    max_iter : int, optional
        IPOPT iterations per start, at least 1.
    check_speeds : array_like, optional
        Speeds [m/s] of the eigenvalue check; default 0 to max(15, the
        objective's top speed) in 1 cm/s steps.

    Returns
    -------
    OptimizationResult

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If casadi is not installed, or naming the objective, a constraint,
        ``parameters``, ``starts`` or ``max_iter`` when it is not valid.
    ~bikemodels.errors.ParameterError
        Naming a varied parameter that is unknown, has bad bounds, or whose box
        reaches an ill-defined model.
    """
    try:
        import casadi  # noqa: F401
    except ImportError as exc:
        raise BikemodelsError("optimisation needs casadi: pip install 'bikemodels[casadi]'") from exc
    if not isinstance(objective, (Objective, str)):
        raise BikemodelsError(f"objective must be a string like 'min-weave-speed', got "
                              f"{objective!r}")
    if isinstance(constraints, str) or any(not isinstance(c, (Constraint, str))
                                           for c in constraints):
        raise BikemodelsError("constraints must be a list of strings like 'capsize_speed>=6'")
    obj = objective if isinstance(objective, Objective) else Objective.parse(objective)
    cons = [c if isinstance(c, Constraint) else Constraint.parse(c) for c in constraints]
    if parameters is not None and not isinstance(parameters, WhippleParameters):
        raise BikemodelsError(f"parameters must be WhippleParameters, got "
                              f"{type(parameters).__name__}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, int) or max_iter < 1:
        raise BikemodelsError(f"max_iter must be a positive integer, got {max_iter!r}")
    base = parameters or WhippleParameters.benchmark()
    bounds = parse_bounds(vary)
    check_box(base, bounds)
    if not (isinstance(starts, int) and starts >= 1):
        raise BikemodelsError(f"starts must be a positive integer, got {starts!r}")

    nlp = _NLP(base, bounds, obj, cons, max_iter)
    centre = np.array([0.5 * (lo + hi) for lo, hi in bounds.values()])
    per_axis = max(2, min(7, int(round(60 ** (1.0 / len(bounds))))))
    points, scores = _coarse_scores(base, bounds, obj, cons, per_axis)
    order = sorted(range(len(points)), key=lambda i: scores[i])
    x0s = [centre] + [points[i] for i in order[:starts - 1]]

    results = []
    for x0 in x0s:
        results.append(_solve_from(nlp, base, x0, obj))
    converged = [r for r in results if r[0].status == "converged"]
    if converged:
        best = min(converged, key=lambda r: r[1])
    elif any(r[0].status == "failed" for r in results):
        best = next(r for r in results if r[0].status == "failed")
    else:
        best = results[0]
    start, fval, sol, bnds = best[0], best[1], best[2], best[3]
    return _result(nlp, base, obj, [r[0] for r in results], start, fval, sol, bnds, check_speeds)


def _solve_from(nlp, base, x0, obj):
    extra0 = _initial_extras(nlp, x0, base)
    sol, stats, seconds, bnds = nlp.solve(x0, extra0)
    iterations = int(stats.get("iter_count", 0))
    if obj.kind == "max-margin" and _status(stats)[0] == "converged":
        # exchange: add the worst speed of a fine scan until it agrees with sigma
        for _ in range(6):
            z = np.array(sol["x"]).ravel()
            params = base.replace(**dict(zip(nlp.names, z[:len(nlp.names)])))
            worst_v, worst = _worst_speed(params, obj.band)
            sigma = z[len(nlp.names) + nlp.extra_names.index("margin")]
            if worst <= -sigma + 1e-6:
                break
            nlp.add_margin_speed(worst_v)
            sol, stats, more, bnds = nlp.solve(z[:len(nlp.names)], z[len(nlp.names):])
            seconds += more
            iterations += int(stats.get("iter_count", 0))
    status, reason = _status(stats)
    fval = float(sol["f"])
    start = Start(x0=dict(zip(nlp.names, map(float, x0))), status=status, reason=reason,
                  iterations=iterations, objective=_user_objective(obj, fval), seconds=seconds)
    return start, fval, sol, bnds


def _worst_speed(params, band, n=1001):
    m = Whipple(params).linear_matrices()
    speeds = np.linspace(*band, n)
    real = stability.eigenvalues(m.M, m.C1, m.K0, m.K2, m.g, speeds).real.max(axis=1)
    i = int(np.argmax(real))
    return float(speeds[i]), float(real[i])


def _user_objective(obj, fval):
    return fval if obj.kind == "min-weave-speed" else -fval


def _result(nlp, base, obj, starts, start, fval, sol, bnds, check_speeds):
    k = len(nlp.names)
    z = np.array(sol["x"]).ravel()
    # IPOPT may relax bounds by ~1e-8: report and check the point inside them
    x = np.clip(z[:k], *(np.array(b) for b in zip(*nlp.bounds.values())))
    optimum = dict(zip(nlp.names, map(float, x)))
    params = base.replace(**optimum)
    m = Whipple(params).linear_matrices()
    vmax = max(15.0, obj.band[-1] if obj.band else 0.0)
    speeds = np.linspace(0.0, vmax, int(round(vmax * 100)) + 1) if check_speeds is None else check_speeds
    res = stability.analyse(m.M, m.C1, m.K0, m.K2, m.g, speeds)

    # multipliers of active bounds and constraints (casadi/IPOPT sign
    # convention: grad f + J^T lam_g + lam_x = 0 for the minimised f, so an
    # active lower bound has lam <= 0 and an active upper bound lam >= 0);
    # ``sensitivity`` is d(objective as reported)/d(bound or constraint level).
    sign = 1.0 if obj.kind == "min-weave-speed" else -1.0
    lam_x, lam_g = np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel()
    g = np.array(sol["g"]).ravel()
    lbx, ubx = bnds
    names = nlp.names + nlp.extra_names
    multipliers = {}
    for i, name in enumerate(names):
        tol = 1e-7 * max(1.0, abs(ubx[i] - lbx[i]))
        side = "lower" if abs(z[i] - lbx[i]) <= tol else "upper" if abs(z[i] - ubx[i]) <= tol else None
        if side and abs(lam_x[i]) > 1e-9:
            multipliers[f"{name} {side} bound"] = {
                "bound": float(lbx[i] if side == "lower" else ubx[i]),
                "multiplier": float(lam_x[i]), "sensitivity": float(-sign * lam_x[i])}
    for j, name in enumerate(nlp.g_names):
        if abs(lam_g[j]) > 1e-9:
            multipliers[name] = {"value": float(g[j]), "multiplier": float(lam_g[j])}

    nlp_value = _user_objective(obj, fval)
    checks = {"starts_used": len(starts), "why_multistart": (
        "not convex: the weave speed exists only on part of the box and the margin is a min-max; "
        "starts are the box centre and the best points of a coarse grid scored exactly"),
        "check_grid": [float(speeds[0]), float(speeds[-1]), int(len(speeds))]}
    if obj.kind == "min-weave-speed":
        checks["weave_speed_nlp"] = nlp_value
        checks["weave_speed_difference"] = (None if res.weave_speed is None
                                            else abs(res.weave_speed - nlp_value))
        objective = res.weave_speed if res.weave_speed is not None else nlp_value
    elif obj.kind == "max-stable-range":
        widths = [min(hi, obj.band[0]) - lo for lo, hi in res.stable_ranges if lo < obj.band[0]]
        objective = max(widths, default=0.0)
        checks["stable_range_width_nlp"] = nlp_value
        checks["stable_range_difference"] = abs(objective - nlp_value)
    else:
        _, worst = _worst_speed(params, obj.band)
        objective = -worst
        checks["margin_nlp"] = nlp_value
        checks["margin_difference"] = abs(objective - nlp_value)
        checks["margin_speeds"] = [float(v) for v in nlp.margin_speeds]
    if start.status != "converged":
        objective = None
    return OptimizationResult(
        status=start.status, reason=start.reason, objective_name=_name(obj), optimum=optimum,
        objective=None if objective is None else float(objective), weave_speed=res.weave_speed,
        capsize_speed=res.capsize_speed, stable_ranges=res.stable_ranges,
        multipliers=multipliers, starts=starts, checks=checks, parameters=params, stability=res)


def _name(obj):
    return obj.kind + "".join(f":{v:g}" for v in obj.band)
