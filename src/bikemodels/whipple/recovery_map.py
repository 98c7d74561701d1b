"""Nonlinear recovery maps: how big a push a riderless bicycle survives.

(The module is ``recovery_map``, not ``recovery``: a submodule of that name
would replace the function ``bikemodels.whipple.recovery`` on the package
once imported.)

    >>> from bikemodels.whipple import recovery
    >>> result = recovery("roll-rate", np.arange(3.0, 8.1, 0.5), rear_crowns=[0, 0.1, 0.3])
    >>> result.frame          # one row per (crown pair, speed)

From upright steady rolling at each speed, the bicycle gets one kick (an
initial roll angle [rad], or a roll-rate or steer-rate impulse from upright
[rad/s]) and
the full nonlinear model (:meth:`Whipple.simulate`, the native Dormand-Prince
integrator with its terminal events) runs without rider torques until the
horizon. A run is

* **fallen** when it ends early: the roll angle reaches ± :data:`FALL_ROLL` or a
  wheel's normal force reaches zero (the wheel lifts: the rolling-contact
  model ends there), located by the integrator's events;
* **recovered** when it runs the whole horizon and roll and steer end
  inside the band :data:`RECOVERED_BAND` and still shrinking (see
  :func:`classify`);
* **not settled** otherwise (still wobbling, or growing, at the horizon).

The value per speed and kick sign is the largest kick up to which every
kick recovers: a coarse scan of :data:`COARSE_STEPS` kicks up to the largest
kick asked for, then bisection between the last recovered and the first
failing kick of the scan, to ``tolerance`` (default
:data:`TOLERANCE_FRACTION` of the largest kick). Every coarse kick is run,
so kicks that recover again above the first failure (a recovered set with
gaps) are reported, not hidden. "Every kick recovers" is verified on the
scan's grid and at the bisection's points, not between them.

Where the least-damped linear mode decays slowly (close to the weave and
capsize speeds), a kick of a few hundredths of a radian per second may
still lie outside the band at the horizon: there the map measures the
horizon, not the basin. Well inside the self-stable range (and everywhere
outside it, where the value is 0 within the tolerance) the map does not
depend on the horizon beyond :data:`DEFAULT_HORIZON`.

Speeds and crown pairs are independent: they run on threads in this process
(the native integrator releases the GIL), or on the Dask runner with
``workers=N`` / ``scheduler=ADDRESS``.
"""
from __future__ import annotations

import math
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..errors import BikemodelsError, ParameterError
from .._native.whipple_toroidal import NativeModelError
from .model import Whipple
from .parameters import WhippleParameters
from .recovery_thresholds import (ATOL, COARSE_STEPS, DEFAULT_HORIZON, DEFAULT_MAX_KICK,
                                  FALL_ROLL, KICKS, MAX_POINTS, RECOVERED_BAND, RTOL,
                                  SETTLE_WINDOW, SETTLED_FLOOR, TOLERANCE_FRACTION)
from .stability_limits import MAX_SPEED

#: Integrators a map may use (``Whipple.simulate``'s methods with events).
METHODS = ("native", "stiff", "RK45", "DOP853", "LSODA", "BDF", "Radau")

COLUMNS = ["rear_crown", "front_crown", "speed", "linear_stable", "max_real",
           "recovered", "recovered_positive", "recovered_negative",
           "first_failing_positive", "first_failing_negative",
           "failure_positive", "failure_negative", "gaps_positive", "gaps_negative",
           "simulations"]


@dataclass(frozen=True)
class Outcome:
    """One kicked run: recovered or not, and why.

    Attributes
    ----------
    recovered : bool
        The run recovered (see :func:`classify`).
    reason : str
        'recovered', or why not: 'fell: ...' (the run's termination),
        'not settled: ...' or 'growing: ...' (with the peak angles [rad]).
    """

    recovered: bool
    reason: str


def kicked_run(bike: Whipple, speed: float, kind: str, kick: float, *,
               horizon: float = DEFAULT_HORIZON, rtol: float = RTOL, atol: float = ATOL,
               t_eval=None, method: str = "native"):
    """The nonlinear run of one kick, as the map runs it.

    From upright steady rolling at ``speed``, the kick, then
    :meth:`~bikemodels.whipple.model.Whipple.simulate` without rider torques
    until ``horizon``, ended early by a fall (roll reaching ±
    :data:`FALL_ROLL`, or a wheel's normal force reaching zero).

    Parameters
    ----------
    bike : ~bikemodels.whipple.model.Whipple
        The bicycle.
    speed : float
        Forward speed of the steady rolling [m/s].
    kind : str
        'roll' (an initial roll angle), 'roll-rate' or 'steer-rate' (an
        impulse from upright): a key of :data:`KICKS`.
    kick : float
        The kick, signed [rad for 'roll', rad/s for the rates].
    horizon : float, optional
        Length of the run [s]; default :data:`DEFAULT_HORIZON`.
    rtol : float, optional
        The integrator's relative tolerance; default :data:`RTOL`.
    atol : float, optional
        Its absolute tolerance [state units]; default :data:`ATOL`.
    t_eval : array_like, optional
        Output times [s]; by default 0 and every 0.05 s over the last two
        :data:`SETTLE_WINDOW` of the horizon, what :func:`classify` reads.
    method : str, optional
        :meth:`~bikemodels.whipple.model.Whipple.simulate`'s: 'native' (the
        compiled Dormand-Prince, default); a ``solve_ivp`` name drives the
        native right-hand side from scipy.

    Returns
    -------
    ~bikemodels.whipple.model.Simulation
        The run; its ``termination`` is None when it lasted the whole horizon.

    Raises
    ------
    KeyError
        ``kind`` is not a key of :data:`KICKS` (:func:`recovery` checks it first).
    ~bikemodels.errors.ParameterError
        From :meth:`~bikemodels.whipple.model.Whipple.simulate`: a kick not
        finite, or an initial roll angle out of range.
    """
    argument, _ = KICKS[kind]
    if t_eval is None:
        t_eval = np.concatenate([[0.0], _window_times(horizon)])
    return bike.simulate(horizon, speed=speed, **{argument: kick}, t_eval=t_eval,
                         rtol=rtol, atol=atol, roll_limit=FALL_ROLL, method=method)


def _window_times(horizon):
    start = horizon - 2 * SETTLE_WINDOW
    return np.linspace(start, horizon, int(round(2 * SETTLE_WINDOW / 0.05)) + 1)


def classify(run, horizon: float) -> Outcome:
    """Recovered, fallen or not settled, from a :func:`kicked_run` run.

    Recovered: the run lasted the whole horizon, and over the last
    :data:`SETTLE_WINDOW` the roll and steer angles stay within ±
    :data:`RECOVERED_BAND` and their peak is below that of the window before
    (still shrinking: a slowly growing mode that has not yet left the band
    is not recovered) or below :data:`SETTLED_FLOOR`.

    Parameters
    ----------
    run : ~bikemodels.whipple.model.Simulation
        From :func:`kicked_run`, with output times in both of the last two
        settle windows.
    horizon : float
        The horizon the run was asked for [s].

    Returns
    -------
    Outcome
        Recovered, or not with the reason: 'fell: <termination>' (the run
        ended early), 'not settled: ...' (the last window's peak above the
        band) or 'growing: ...' (the peak not shrinking), peaks in rad.
    """
    if run.termination is not None:
        return Outcome(False, f"fell: {run.termination}")
    names = run.bike.state_names
    angles = np.abs(run.y[:, [names.index("roll"), names.index("steer")]]).max(axis=1)
    last = run.t >= horizon - SETTLE_WINDOW
    before = (run.t >= horizon - 2 * SETTLE_WINDOW) & ~last
    peak_last, peak_before = angles[last].max(), angles[before].max()
    if peak_last > RECOVERED_BAND:
        return Outcome(False, f"not settled: |roll|, |steer| up to {peak_last:.3g} rad "
                              f"in the last {SETTLE_WINDOW:g} s")
    if peak_last >= peak_before and peak_last > SETTLED_FLOOR:
        return Outcome(False, f"growing: |roll|, |steer| peak {peak_before:.3g} then "
                              f"{peak_last:.3g} rad over the last {2 * SETTLE_WINDOW:g} s")
    return Outcome(True, "recovered")


@dataclass(frozen=True)
class SignResult:
    """The map's value for one speed and kick sign (kicks in the kind's unit,
    rad or rad/s).

    Attributes
    ----------
    recovered : float
        The largest kick (magnitude) up to which every kick recovers.
    first_failing : float or None
        A failing kick within the tolerance above it; None: none failed up
        to the largest kick scanned.
    failure : str
        Why that kick failed (the :class:`Outcome` reason; "" when none failed).
    gaps : bool
        A coarse kick above the first failure recovered again.
    simulations : int
        The runs made.
    """

    recovered: float            # largest kick (magnitude) up to which every kick recovers
    first_failing: float | None  # a failing kick within the tolerance above it; None: none up to max
    failure: str                # why that kick failed ("" when none failed)
    gaps: bool                  # a coarse kick above the first failure recovered again
    simulations: int


def kick_outcome(bike: Whipple, speed: float, kind: str, kick: float,
                 horizon: float = DEFAULT_HORIZON, rtol: float = RTOL,
                 method: str = "native") -> Outcome:
    """Recovered or not, and why, for one signed kick.

    Parameters
    ----------
    bike : Whipple
    speed : float
        Forward speed [m/s].
    kind : {'roll', 'roll-rate', 'steer-rate'}
    kick : float
        Signed kick [rad or rad/s].
    horizon, rtol, method
        As for :func:`kicked_run` (atol follows rtol).

    Returns
    -------
    Outcome
        :func:`classify`'s verdict; a run whose equations turn singular on the
        way down (seen at 0.2 m/s: roll 1.36 rad, steer 0.98 rad) ends with a
        'solver stopped' termination, a fall. A kicked start pose with no
        contact solution is not recovered either, its reason starting "no
        start state" (a 5 m barrel roller rolled 0.63 rad would touch the road
        3 m to the side).
    """
    try:
        run = kicked_run(bike, speed, kind, kick, horizon=horizon, rtol=rtol,
                         atol=rtol * ATOL / RTOL, method=method)
    except NativeModelError as exc:
        return Outcome(False, f"no start state: {exc}")
    return classify(run, horizon)


def scan_sign(bike: Whipple, speed: float, kind: str, sign: int, max_kick: float,
              tolerance: float, horizon: float = DEFAULT_HORIZON, rtol: float = RTOL,
              method: str = "native") -> SignResult:
    """The largest kick of one sign recovered from at one speed: a coarse scan
    of :data:`COARSE_STEPS` kicks up to ``max_kick``, then bisection.

    Every coarse kick (evenly spaced, ``max_kick / COARSE_STEPS`` apart) is
    run, so kicks that recover again above the first failure (gaps) are
    seen; then the interval between the last recovered and the first
    failing coarse kick is bisected down to ``tolerance``. A run whose
    equations turn singular ends with a 'solver stopped' termination and
    counts as a fall.

    Parameters
    ----------
    bike : ~bikemodels.whipple.model.Whipple
        The bicycle.
    speed : float
        Forward speed [m/s].
    kind : str
        'roll', 'roll-rate' or 'steer-rate' (a key of :data:`KICKS`).
    sign : int
        +1 or -1: the direction of every kick.
    max_kick : float
        The largest kick scanned (magnitude) [rad or rad/s].
    tolerance : float
        The bisection's final interval [rad or rad/s].
    horizon : float, optional
        Length of each run [s]; default :data:`DEFAULT_HORIZON`.
    rtol : float, optional
        The integrator's relative tolerance (the absolute one scaled with it,
        ``rtol * ATOL / RTOL``); default :data:`RTOL`.
    method : str, optional
        The integrator, as :func:`kicked_run`'s.

    Returns
    -------
    SignResult
        The value, the first failing kick and why, gaps, the runs made.
    """
    count = 0

    def outcome(kick):
        nonlocal count
        count += 1
        return kick_outcome(bike, speed, kind, sign * kick, horizon, rtol, method)

    kicks = max_kick * np.arange(1, COARSE_STEPS + 1) / COARSE_STEPS
    results = [outcome(k) for k in kicks]
    failing = [i for i, r in enumerate(results) if not r.recovered]
    if not failing:
        return SignResult(float(max_kick), None, "", False, count)
    first = failing[0]
    gaps = any(r.recovered for r in results[first + 1:])
    lo, hi, why = (kicks[first - 1] if first else 0.0), kicks[first], results[first].reason
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        result = outcome(mid)
        if result.recovered:
            lo = mid
        else:
            hi, why = mid, result.reason
    return SignResult(float(lo), float(hi), why, gaps, count)


def recover_at(parameter_values: dict, speed: float, kind: str, max_kick: float,
               tolerance: float, horizon: float, rtol: float, method: str = "native") -> dict:
    """One row of the map (both kick signs) for one parameter set and speed;
    what each thread or Dask task runs (picklable by reference).

    Parameters
    ----------
    parameter_values : dict
        The bicycle, as ``WhippleParameters.to_dict()`` (SI units).
    speed : float
        Forward speed [m/s].
    kind : str
        'roll', 'roll-rate' or 'steer-rate' (a key of :data:`KICKS`).
    max_kick : float
        The largest kick scanned [rad or rad/s].
    tolerance : float
        The bisection tolerance [rad or rad/s].
    horizon : float
        Length of each run [s].
    rtol : float
        The integrator's relative tolerance.
    method : str, optional
        The integrator, as :func:`kicked_run`'s.

    Returns
    -------
    dict
        The map's columns from ``recovered`` on (:data:`COLUMNS`):
        ``recovered`` the smaller of the two signs' values, then per sign
        (``_positive``, ``_negative``) the value, the first failing kick
        (None: none), its failure and gaps, and the runs made.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        ``parameter_values`` not a valid parameter set.
    """
    bike = Whipple(WhippleParameters.from_dict(parameter_values))
    plus, minus = (scan_sign(bike, speed, kind, s, max_kick, tolerance, horizon, rtol, method)
                   for s in (+1, -1))
    return {"recovered": min(plus.recovered, minus.recovered),
            "recovered_positive": plus.recovered, "recovered_negative": minus.recovered,
            "first_failing_positive": plus.first_failing,
            "first_failing_negative": minus.first_failing,
            "failure_positive": plus.failure, "failure_negative": minus.failure,
            "gaps_positive": plus.gaps, "gaps_negative": minus.gaps,
            "simulations": plus.simulations + minus.simulations}


@dataclass
class RecoveryMap:
    """A recovery map, as :func:`recovery` returns it.

    Attributes
    ----------
    frame : pandas.DataFrame
        One row per (crown pair, speed), columns :data:`COLUMNS`: crown
        radii [m], speed [m/s], kicks in ``unit``; ``max_real`` [1/s] the
        least-damped linear eigenvalue's real part; ``first_failing_*`` NaN
        where no kick up to ``max_kick`` failed.
    kind : str
        The kick: 'roll', 'roll-rate' or 'steer-rate'.
    unit : str
        The kicks' unit: 'rad' or 'rad/s'.
    max_kick : float
        The largest kick scanned [unit].
    tolerance : float
        The bisection tolerance [unit].
    horizon : float
        Length of each run [s].
    stable_ranges : dict
        {(rcR, rcF): [(lo, hi), ...]}: the self-stable speed ranges of the
        linear analysis [m/s] over the map's speeds.
    seconds : float
        Wall time of the simulations [s].
    where : str
        Where they ran (threads in this process, or the Dask cluster).
    failed : list
        (row, reason) of rows whose task failed even after its retries (NaN
        there).
    """

    frame: pd.DataFrame
    kind: str
    unit: str
    max_kick: float
    tolerance: float
    horizon: float
    stable_ranges: dict
    seconds: float
    where: str
    failed: list = field(default_factory=list)

    @property
    def simulations(self) -> int:
        """The runs made for the whole map (a failed row counts none)."""
        return int(np.nansum(self.frame["simulations"].to_numpy(dtype=float)))

    def to_dict(self):
        """The map, JSON-ready (NaN as null).

        Returns
        -------
        dict
            ``kick``, ``unit``, ``max_kick``, ``tolerance``, ``horizon`` [s],
            ``thresholds`` (:func:`thresholds`), ``stable_ranges`` (one entry
            per crown pair, [m/s]), ``simulations`` and ``rows`` (the frame's
            records).
        """
        import json

        return {"kick": self.kind, "unit": self.unit, "max_kick": self.max_kick,
                "tolerance": self.tolerance, "horizon": self.horizon,
                "thresholds": thresholds(),
                "stable_ranges": [{"rear_crown": r, "front_crown": f,
                                   "ranges": [[lo, hi] for lo, hi in ranges]}
                                  for (r, f), ranges in self.stable_ranges.items()],
                "simulations": self.simulations,
                "rows": json.loads(self.frame.to_json(orient="records"))}


def thresholds() -> dict:
    """The classification's constants, named as in this module.

    Returns
    -------
    dict
        ``recovered_band_rad``, ``settle_window_s``, ``settled_floor_rad``,
        ``fall_roll_rad``, ``coarse_steps``, ``rtol`` and ``atol``.
    """
    return {"recovered_band_rad": RECOVERED_BAND, "settle_window_s": SETTLE_WINDOW,
            "settled_floor_rad": SETTLED_FLOOR, "fall_roll_rad": FALL_ROLL,
            "coarse_steps": COARSE_STEPS, "rtol": RTOL, "atol": ATOL}


def _crown_list(values, name, default):
    if values is None:
        return [default]
    values = list(np.atleast_1d(np.asarray(values, dtype=float)))
    if not values:
        raise ParameterError(name, "needs at least one crown radius")
    return [float(v) for v in values]


def _check(kind, speeds, max_kick, tolerance, horizon, rtol, method):
    if kind not in KICKS:
        raise BikemodelsError(f"kick must be one of {', '.join(KICKS)}, got {kind!r}")
    try:
        speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    except (TypeError, ValueError):
        raise BikemodelsError("speeds must be numbers") from None
    if speeds.ndim != 1 or speeds.size == 0:
        raise BikemodelsError("speeds: no speeds given (an empty range)")
    if not (np.isfinite(speeds).all() and (speeds >= 0).all() and (speeds <= MAX_SPEED).all()):
        raise BikemodelsError(f"speeds must be finite, from 0 to {MAX_SPEED:g} m/s")
    unit = KICKS[kind][1]
    if max_kick is None:
        max_kick = DEFAULT_MAX_KICK[kind]
    if not (isinstance(max_kick, (int, float)) and math.isfinite(max_kick) and max_kick > 0):
        raise ParameterError("max_kick", f"must be a positive number [{unit}], got {max_kick!r}")
    if kind == "roll" and max_kick >= FALL_ROLL:
        raise ParameterError("max_kick", f"a roll kick must be below the fall limit "
                                         f"{FALL_ROLL:g} rad, got {max_kick:g}")
    if tolerance is None:
        tolerance = TOLERANCE_FRACTION * max_kick
    if not (isinstance(tolerance, (int, float)) and 0 < tolerance < max_kick / COARSE_STEPS):
        raise ParameterError("tolerance", f"must be positive and below a coarse step "
                                          f"({max_kick / COARSE_STEPS:g} {unit}), got {tolerance!r}")
    if not (isinstance(horizon, (int, float)) and math.isfinite(horizon)
            and 2 * SETTLE_WINDOW < horizon <= 600):
        raise ParameterError("horizon", f"must lie in ({2 * SETTLE_WINDOW:g}, 600] s (two "
                                        f"settle windows of {SETTLE_WINDOW:g} s), got {horizon!r}")
    if not (isinstance(rtol, (int, float)) and 1e-13 <= rtol <= 1e-4):
        raise ParameterError("rtol", f"must lie in [1e-13, 1e-4], got {rtol!r}")
    if method not in METHODS:
        raise ParameterError("method", f"must be one of {', '.join(METHODS)}, got {method!r}")
    return speeds, float(max_kick), float(tolerance), float(horizon), float(rtol)


def recovery(kick: str = "roll-rate", speeds=None, parameters: WhippleParameters | None = None,
             *, rear_crowns=None, front_crowns=None, max_kick: float | None = None,
             horizon: float = DEFAULT_HORIZON, tolerance: float | None = None,
             rtol: float = RTOL, method: str = "native", threads: int | None = None,
             workers: int | None = None, scheduler: str | None = None, retries: int = 3,
             progress=None) -> RecoveryMap:
    """The recovery map of one kind of kick over speeds and crown pairs.

    Per speed, crown pair and kick sign, the largest kick up to which every
    kick recovers (:func:`scan_sign`); see the module docstring for what is
    recovered.

    Parameters
    ----------
    kick : str, optional
        'roll' [rad], 'roll-rate' or 'steer-rate' [rad/s]; default 'roll-rate'.
    speeds : array_like, optional
        Forward speeds [m/s], from 0 to ``MAX_SPEED``; default 0-10 m/s in
        0.5 m/s steps.
    parameters : ~bikemodels.whipple.parameters.WhippleParameters, optional
        The bicycle; default the Meijaard et al. (2007) benchmark.
    rear_crowns : sequence of float, optional
        Rear tyre crown radii [m]; default the parameters' rcR.
    front_crowns : sequence of float, optional
        Front tyre crown radii [m], every one paired with every rear one;
        default the parameters' rcF.
    max_kick : float, optional
        The largest kick scanned [rad or rad/s]; default
        :data:`DEFAULT_MAX_KICK` of the kind; a roll kick below :data:`FALL_ROLL`.
    horizon : float, optional
        Length of each run [s], more than two :data:`SETTLE_WINDOW` and at
        most 600; default :data:`DEFAULT_HORIZON`.
    tolerance : float, optional
        The bisection tolerance [rad or rad/s], positive and below a coarse
        step (``max_kick / COARSE_STEPS``); default :data:`TOLERANCE_FRACTION`
        of ``max_kick``.
    rtol : float, optional
        The integrator's relative tolerance, in [1e-13, 1e-4]; default :data:`RTOL`.
    method : str, optional
        The integrator, as :meth:`~bikemodels.whipple.model.Whipple.simulate`'s
        (one of :data:`METHODS`; default the compiled Dormand-Prince 5(4);
        "RK45" is scipy's, on the same native right-hand side: the baseline
        of bench/bench_recovery.py).
    threads : int, optional
        In-process threads, 1 to 256; default the machine's cores.
    workers : int, optional
        Run on a local Dask cluster of that many workers instead.
    scheduler : str, optional
        Run on a running Dask scheduler (tcp://HOST:PORT) instead.
    retries : int, optional
        On Dask, how often a failed row is retried (default 3).
    progress : callable, optional
        ``progress(done, total)``, called as rows finish.

    Returns
    -------
    RecoveryMap
        One row per (crown pair, speed), with the linear self-stable ranges.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``max_kick``, ``tolerance``, ``horizon``, ``rtol``, ``method``,
        ``threads``, or the parameter (rcR, rcF) of a crown radius out of range.
    ~bikemodels.errors.BikemodelsError
        An unknown ``kick``; ``speeds`` empty, not numbers, not finite or
        outside 0 to ``MAX_SPEED``; more than :data:`MAX_POINTS` map points;
        both or invalid ``workers`` and ``scheduler``.
    """
    base = WhippleParameters.benchmark() if parameters is None else parameters
    speeds = np.arange(0.0, 10.01, 0.5) if speeds is None else speeds
    speeds, max_kick, tolerance, horizon, rtol = _check(kick, speeds, max_kick, tolerance,
                                                        horizon, rtol, method)
    rears = _crown_list(rear_crowns, "rcR", base.rcR)
    fronts = _crown_list(front_crowns, "rcF", base.rcF)
    crowns = [(r, f) for r in rears for f in fronts]
    sets = {pair: base.replace(rcR=pair[0], rcF=pair[1]) for pair in crowns}  # validates
    if len(crowns) * speeds.size > MAX_POINTS:
        raise BikemodelsError(f"{len(crowns)} crown pairs x {speeds.size} speeds are "
                              f"{len(crowns) * speeds.size} map points; at most {MAX_POINTS} "
                              "(recovery.MAX_POINTS): fewer speeds or crowns, or several maps")
    if workers is not None or scheduler is not None:
        from ..dask_runner import check_cluster_options

        check_cluster_options(workers, scheduler)
    if threads is not None and not (isinstance(threads, int) and 1 <= threads <= 256):
        raise ParameterError("threads", f"must be an integer from 1 to 256, got {threads!r}")
    points = [(pair, float(v)) for pair in crowns for v in speeds]
    arguments = [(sets[pair].to_dict(), v, kick, max_kick, tolerance, horizon, rtol, method)
                 for pair, v in points]
    progress = progress or (lambda done, total: None)
    t0 = time.perf_counter()
    if workers is None and scheduler is None:
        rows, where, failed = _on_threads(arguments, threads or os.cpu_count() or 1, progress)
    else:
        from ..dask_runner import run_tasks

        outcome = run_tasks(recover_at, arguments, workers=workers, scheduler=scheduler,
                            retries=retries, progress=progress)
        rows, where = outcome.results, outcome.where
        failed = [(f.index, f.reason) for f in outcome.failures]
    seconds = time.perf_counter() - t0
    linear = {pair: _linear(sets[pair], speeds) for pair in crowns}
    records = []
    for (pair, v), row in zip(points, rows):
        stable, max_real = linear[pair][1][float(v)]
        record = {"rear_crown": pair[0], "front_crown": pair[1], "speed": v,
                  "linear_stable": stable, "max_real": max_real}
        record.update(row if row is not None else {c: np.nan for c in COLUMNS[5:]})
        records.append(record)
    frame = pd.DataFrame.from_records(records, columns=COLUMNS)
    for column in ("first_failing_positive", "first_failing_negative"):
        frame[column] = frame[column].astype(float)  # None: nothing failed up to max_kick
    return RecoveryMap(frame, kick, KICKS[kick][1], max_kick, tolerance, horizon,
                       {pair: linear[pair][0] for pair in crowns}, seconds, where, failed)


def _on_threads(arguments, threads, progress):
    rows = [None] * len(arguments)
    with ThreadPoolExecutor(max_workers=min(threads, max(len(arguments), 1))) as pool:
        futures = [pool.submit(recover_at, *a) for a in arguments]
        for k, fut in enumerate(futures):
            rows[k] = fut.result()
            progress(k + 1, len(futures))
    return rows, f"in-process, {threads} thread{'s' * (threads != 1)}", []


def _linear(params, speeds):
    """(self-stable ranges over the map's speeds, {speed: (stable, max real part)})."""
    from . import hurwitz, stability

    m = Whipple(params).linear_matrices()
    lo, hi = float(speeds.min()), float(speeds.max())
    ranges = hurwitz.stable_ranges(m.M, m.C1, m.K0, m.K2, m.g, lo, max(hi, lo + 1e-9))
    ev = stability.eigenvalues(m.M, m.C1, m.K0, m.K2, m.g, speeds)
    max_real = ev.real.max(axis=1)
    return ranges, {float(v): (bool(r < 0), float(r)) for v, r in zip(speeds, max_real)}
