"""Parameter sweeps: weave/capsize speeds and self-stable ranges over a grid, on Dask.

    >>> from bikemodels.whipple.sweep import sweep
    >>> table = sweep({"rcR": np.linspace(0, 0.3, 31), "rcF": np.linspace(0, 0.2, 21)})
    >>> table.frame        # one row per grid point

Per grid point: M, C1, K0, K2 from the native linearisation, the weave and
capsize speeds and the self-stable ranges exactly from the Hurwitz
polynomials (:mod:`bikemodels.whipple.hurwitz`, equal to the eigenvalue
route), and the eigenvalues at every requested speed from the native
batched solver (the largest real part gives the margin over the speeds).

The grid is cut into chunks, run by :mod:`bikemodels.dask_runner`: in this
process by default, on a local Dask cluster (``workers=N``) or on an
existing one (``scheduler=ADDRESS``). Results are gathered chunk by chunk as they finish
(so nothing finished is lost); a chunk whose worker dies is rescheduled
(Dask's ``allowed-failures``), one that raises is retried (``retries``), and
one that still fails leaves NaN rows listed in ``SweepResult.failed`` while
every other row is kept. The table is the same whichever way it ran: it is
assembled in grid order from the same deterministic computations.
"""
from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..dask_runner import check_cluster_options, run_tasks
from ..errors import BikemodelsError
from . import hurwitz, stability
from .design_space import grid_points, linear_matrices_batch, parse_axes
from .parameters import WhippleParameters
from .stability_limits import MAX_SPEED, MAX_SPEEDS

DEFAULT_SPEEDS = np.linspace(0.0, 10.0, 201)
CHUNK = 250  # grid points per task: ~0.1-0.2 s of work, small enough to spread
MAX_CHUNK = 100_000  # grid points per task: its matrices and eigenvalues stay ~0.1 GB
#: Most eigenvalue problems of one sweep (grid points x speeds): 1e8 take
#: ~8 minutes in one process (~5 us each, measured: 2000 points at the 201
#: default speeds in 2 s); more are refused rather than run silently for an
#: hour: fewer points or speeds, or several sweeps.
MAX_EVALUATIONS = 100_000_000
RESULT_COLUMNS = ["weave_speed", "capsize_speed", "stable_low", "stable_high", "stable_width",
                  "stable_ranges", "max_real"]


@dataclass
class SweepResult:
    """What a sweep returns.

    Attributes
    ----------
    frame : pandas.DataFrame
        One row per grid point: the varied parameters (SI units), then
        RESULT_COLUMNS: weave and capsize speeds [m/s] (Meijaard 2007; NaN
        where none lies in the speed range), the widest self-stable range
        (stable_low, stable_high, stable_width [m/s]), every stable range as
        ``lo:hi;...`` and the largest real part of the eigenvalues over the
        speeds, max_real [1/s].
    speeds : numpy.ndarray
        The speed grid [m/s].
    axes : dict
        Parameter name -> its values, in grid order.
    seconds : float
        Wall time of the sweep [s].
    where : str
        How it ran (in this process, a local cluster, a scheduler).
    failed : list of (int, int, str)
        (first row, end row, reason) of the chunks that failed even after
        their retries (NaN there; every other row is complete).
    """

    frame: pd.DataFrame
    speeds: np.ndarray
    axes: dict
    seconds: float
    where: str
    failed: list = dataclasses.field(default_factory=list)  # (first row, end row, reason): NaN rows

    def to_dict(self):
        """The result as plain JSON data: the axes, the speed grid as
        [first, last, count] [m/s] and the rows (``bikemodels sweep --format
        json``).

        Returns
        -------
        dict
        """
        rows = json.loads(self.frame.to_json(orient="records"))
        return {"axes": {k: [float(x) for x in v] for k, v in self.axes.items()},
                "speeds": [float(self.speeds[0]), float(self.speeds[-1]), len(self.speeds)],
                "rows": rows}

    def grid(self, column):
        """One result column reshaped to the grid.

        Parameters
        ----------
        column : str
            A numeric column of ``frame`` (e.g. ``"weave_speed"``).

        Returns
        -------
        numpy.ndarray
            Of shape (len of each axis, in ``axes``' order).
        """
        shape = tuple(len(v) for v in self.axes.values())
        return self.frame[column].to_numpy(dtype=float).reshape(shape)


def evaluate_chunk(base_values: dict, names: list, points: np.ndarray, speeds: np.ndarray):
    """The results of one chunk of grid points; also what a Dask worker runs.

    Parameters
    ----------
    base_values : dict
        The parameters not varied (``WhippleParameters.to_dict``).
    names : list of str
        The varied parameters.
    points : numpy.ndarray
        The chunk's grid points, shape (n, len(names)), SI units.
    speeds : numpy.ndarray
        The speed grid [m/s], increasing.

    Returns
    -------
    numpy.ndarray
        Shape (n, len(RESULT_COLUMNS)), object dtype, columns as
        :class:`SweepResult`'s frame.
    """
    base = WhippleParameters.from_dict(base_values)
    v_lo, v_hi = float(speeds[0]), float(speeds[-1])
    out = np.full((len(points), len(RESULT_COLUMNS)), np.nan, dtype=object)
    M, C1, K0, K2 = linear_matrices_batch(base, names, points)
    g = base.g
    weave, capsize = hurwitz.critical_speeds(M, C1, K0, K2, g)
    all_ranges = hurwitz.stable_ranges_batch(M, C1, K0, K2, g, v_lo, v_hi)
    for i in range(len(points)):
        ranges = all_ranges[i]
        widest = max(ranges, key=lambda r: r[1] - r[0]) if ranges else (np.nan, np.nan)
        ev = stability.eigenvalues(M[i], C1[i], K0[i], K2[i], g, speeds)
        in_range = lambda x: x if np.isfinite(x) and v_lo <= x <= v_hi else np.nan  # noqa: E731
        out[i] = [in_range(weave[i]), in_range(capsize[i]), widest[0], widest[1],
                  (widest[1] - widest[0]) if ranges else 0.0,
                  ";".join(f"{lo:.10g}:{hi:.10g}" for lo, hi in ranges),
                  float(ev.real.max())]
    return out



def sweep(vary, speeds=None, parameters: WhippleParameters | None = None, *,
          workers: int | None = None, scheduler: str | None = None, chunk: int = CHUNK,
          retries: int = 3, progress=None, task=None) -> SweepResult:
    """Sweep the grid ``vary`` (name -> values, or 'NAME=LO:HI:N' strings) at ``speeds``.

    ``workers``: start a local Dask cluster of that many single-threaded
    worker processes; ``scheduler``: connect to a running scheduler; neither:
    run in this process. ``progress(done, total)`` is called as chunks finish.
    ``task``: what each chunk runs, with :func:`evaluate_chunk`'s arguments
    and result (the default); on Dask it must be picklable and importable
    by the workers, e.g. a wrapper that instruments or faults the chunks.

    Parameters
    ----------
    vary : dict or list of str
        Parameter name -> values, or ``NAME=LO:HI:N`` strings (SI units).
    speeds : array_like, optional
        Speeds [m/s]: at least two, increasing, finite, from 0, at most
        MAX_SPEEDS of them up to MAX_SPEED (default 0 to 10 m/s, 201).
    parameters : WhippleParameters, optional
        The parameters not varied (default the benchmark bicycle).
    workers : int, optional
        Local Dask workers (None: in this process).
    scheduler : str, optional
        Address of a running Dask scheduler.
    chunk : int, optional
        Grid points per task, 1 to MAX_CHUNK.
    retries : int, optional
        Times a chunk that raises is retried, 0 to 100.
    progress : callable, optional
        ``progress(done, total)``, called as chunks finish.
    task : callable, optional
        What each chunk runs (default :func:`evaluate_chunk`).

    Returns
    -------
    SweepResult
        One row per grid point; failed chunks are NaN rows in ``failed``.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Naming what is not valid: a ``vary`` entry, ``speeds``, ``chunk``,
        ``retries``, ``workers`` or ``scheduler``, or a sweep of more than
        MAX_EVALUATIONS eigenvalue problems (before anything runs).
    """
    base = WhippleParameters.benchmark() if parameters is None else parameters
    axes = parse_axes(vary, base)
    try:
        speeds = DEFAULT_SPEEDS if speeds is None else np.asarray(speeds, dtype=float)
    except (TypeError, ValueError):
        raise BikemodelsError("speeds must be numbers") from None
    if speeds.ndim != 1 or speeds.size < 2 or not np.isfinite(speeds).all() \
            or not (np.diff(speeds) > 0).all() or speeds[0] < 0:
        raise BikemodelsError("speeds must be at least two increasing, finite, non-negative values")
    if speeds.size > MAX_SPEEDS or speeds[-1] > MAX_SPEED:
        raise BikemodelsError(f"speeds: at most {MAX_SPEEDS} of them up to {MAX_SPEED:g} m/s "
                              f"(stability.MAX_SPEEDS, MAX_SPEED), got {speeds.size} up to "
                              f"{speeds[-1]:g} m/s")
    check_cluster_options(workers, scheduler)
    for name, value, lo, hi in (("chunk", chunk, 1, MAX_CHUNK), ("retries", retries, 0, 100)):
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            raise BikemodelsError(f"{name} must be an integer from {lo} to {hi}, got {value!r}")
    total = math.prod(len(v) for v in axes.values())
    if total * speeds.size > MAX_EVALUATIONS:
        raise BikemodelsError(f"{total:,} grid points at {speeds.size} speeds are "
                              f"{total * speeds.size:.3g} eigenvalue problems; at most "
                              f"{MAX_EVALUATIONS:.3g} (sweep.MAX_EVALUATIONS): fewer points "
                              f"or speeds, or several sweeps")
    names = list(axes)
    points = grid_points(axes)
    chunks = [points[i:i + chunk] for i in range(0, len(points), chunk)]
    base_values = base.to_dict()
    task = task or evaluate_chunk
    t0 = time.perf_counter()
    outcome = run_tasks(task, [(base_values, names, c, speeds) for c in chunks],
                        workers=workers, scheduler=scheduler, retries=retries, progress=progress)
    parts = [_failed_rows(len(c)) if part is None else part
             for c, part in zip(chunks, outcome.results)]
    values = np.concatenate(parts) if parts else np.empty((0, len(RESULT_COLUMNS)))
    frame = pd.DataFrame(points, columns=names)
    for j, col in enumerate(RESULT_COLUMNS):
        frame[col] = values[:, j] if col == "stable_ranges" else values[:, j].astype(float)
    rows = [(f.index * chunk, min((f.index + 1) * chunk, len(points)), f.reason)
            for f in outcome.failures]
    return SweepResult(frame, speeds, axes, time.perf_counter() - t0, outcome.where, rows)


def _failed_rows(n):
    """The NaN rows of a chunk that failed (its ranges empty)."""
    rows = np.full((n, len(RESULT_COLUMNS)), np.nan, dtype=object)
    rows[:, RESULT_COLUMNS.index("stable_ranges")] = ""
    return rows
