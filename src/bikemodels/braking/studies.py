"""Braking studies: every rider x frame x grip x speed x pressure input, one row per run.

    >>> from bikemodels import braking
    >>> res = braking.study("all", "all", [15, 20, 25, 30], "trapezoid:300..1500/13,100,1.0")
    >>> res.frame.groupby(["rider", "grip"]).outcome.value_counts()

Each run is the manoeuvre of ``bikemodels brake`` with the same inputs (the
rider's Table-1 frame size unless frames are given, the default
instruments, free roll 0.2 s), so each row equals that command's events
and summary. The runs are cut into chunks and run by
:mod:`bikemodels.dask_runner`: in this process, on a local cluster
(``workers=N``) or on a running scheduler; a run that fails is one row
with its ``error``, every other row is kept.

The outcome of a run, from its events (signals.event_report), the most
severe first:

- ``nose-over``: the nose-over event (the bike pitched over its front contact);
- ``lift and land``: the rear tyre rose 1 mm clear of the road
  (manoeuvre.LIFT_CLEARANCE) and came down again;
- ``rear lifted``: it rose and the run ended with it in the air;
- ``front lock-up``: the front wheel locked, the rear stayed down;
- ``stands``: none of these, and the bike came to a standstill;
- ``rolling``: none of these, and the input ended with the bike still moving.
"""
from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..dask_runner import check_cluster_options, run_tasks
from ..errors import BikemodelsError, ParameterError
from ..tyre.grip_surfaces import GRIP_SURFACES
from .inputs import PressureSeries, expand_pressure_specs, pressure_input
from .limits import MAX_SPEED
from .manoeuvre import Manoeuvre, run
from .model import BrakingModel
from .parameters import Frame, assemble, load_frame
from .riders import Rider, load_rider, rider, rider_names

#: Most runs of one study: at ~0.05 s each, 10^6 are ~14 hours on one core;
#: more are refused with their count rather than started.
MAX_RUNS = 1_000_000
#: Runs per task: ~0.4 s of work, enough to hide Dask's few ms per task and
#: small enough to spread a study of a hundred runs over several workers.
CHUNK = 8
#: Tasks of a study at most (by default): a larger study gets larger chunks.
#: The client and scheduler spend ~13 ms of CPU a task (bench_study: 16.8 s
#: for 10,000 riders in chunks of 8), CPU the 2 workers of a 2-core machine
#: share; 256 tasks still spread over many workers.
MAX_TASKS = 256
OUTCOMES = ("nose-over", "lift and land", "rear lifted", "front lock-up", "stands", "rolling")
EVENTS = ("front_lockup", "rear_liftoff", "rear_landing", "nose_over")
SUMMARY = ("stopping_distance", "final_speed", "peak_deceleration", "peak_pitch_rate",
           "peak_rear_lift_height")
RESULT_COLUMNS = ["outcome", "ended_by", *(f"{e}_time" for e in EVENTS), *SUMMARY,
                  "wall_time", "error"]


@dataclass(frozen=True)
class StudyRun:
    """The inputs of one run, as ``bikemodels brake`` takes them."""

    rider: Rider
    frame: Frame | None  # None: the test bike scaled to the rider's frame size
    frame_label: str
    grip: str
    speed_kmh: float
    pressure: PressureSeries
    pressure_label: str
    road: object  # a RoadProfile or None
    road_label: str


@dataclass
class StudyResult:
    """What a braking study returns.

    Attributes
    ----------
    frame : pandas.DataFrame
        One row per run: its inputs (rider, sex, stature [m], mass [kg],
        frame, frame_size, grip, speed_kmh [km/h], pressure, pressure_rate
        [bar/s], road) then RESULT_COLUMNS (event times [s] from the start
        of braking, the summary in SI units, wall_time [s]; ``error`` empty
        where the run succeeded).
    seconds : float
        Wall time of the whole study [s].
    where : str
        How it ran (in this process, a local cluster, a scheduler).
    runs : list of StudyRun
        The inputs of each row.
    sampled : bool
        True if the riders were drawn by ``sample:N``.
    """

    frame: pd.DataFrame
    seconds: float
    where: str
    runs: list = field(default_factory=list, repr=False)  # the StudyRun of each row
    sampled: bool = False  # riders drawn by sample:N (rider_sample.py)
    #: sampled riders drawn again because they could not sit on the bike
    #: (rider_sample.draw_riders); 0 for named riders
    redraws: int = 0

    @property
    def failed(self) -> pd.DataFrame:
        """The rows of the runs that failed (``error`` not empty)."""
        return self.frame[self.frame["error"] != ""]


def outcome_of(events: dict, ended_by: str) -> str:
    """The run's outcome (see the module), the most severe its events show.

    Parameters
    ----------
    events : dict
        The run's event report (``BrakingResult.events``: event name -> its
        details or None).
    ended_by : str
        Why the run ended (``stats["ended_by"]``: "standstill", ...).

    Returns
    -------
    str
        One of OUTCOMES.
    """
    if events["nose_over"] is not None:
        return "nose-over"
    if events["rear_liftoff"] is not None:
        return "lift and land" if events["rear_landing"] is not None else "rear lifted"
    if events["front_lockup"] is not None:
        return "front lock-up"
    return "stands" if ended_by == "standstill" else "rolling"


def run_chunk(runs: list) -> list:
    """The result columns of each run; what a Dask worker runs. A run that
    raises is a row with its error; the model of one rider, frame and grip
    is built once per chunk.

    Parameters
    ----------
    runs : list of StudyRun
        The chunk's runs.

    Returns
    -------
    list of tuple
        One tuple in RESULT_COLUMNS' order per run (compact to pickle and to
        hold), in order; NaN for an event that did not happen.
    """
    models = {}
    rows = []
    for r in runs:
        try:
            key = (id(r.rider), id(r.frame), r.grip, id(r.road))
            if key not in models:
                params = assemble(r.rider, frame=r.frame, grip=r.grip,
                                  fit_frame_size=r.frame is None)
                models[key] = BrakingModel(params, road=r.road)
            res = run(models[key], Manoeuvre(r.speed_kmh / 3.6, r.pressure))
        except Exception as exc:  # noqa: BLE001 - one failed run is one row: keep the rest
            rows.append(failed_row(f"{type(exc).__name__}: {exc}"))
            continue
        row = {"outcome": outcome_of(res.events, res.stats["ended_by"]),
               "ended_by": res.stats["ended_by"]}
        for name in EVENTS:
            row[f"{name}_time"] = np.nan if res.events[name] is None else res.events[name]["time"]
        for name in SUMMARY:
            value = res.summary[name]
            row[name] = np.nan if value is None else value
        row["wall_time"] = res.stats["wall_time"]
        row["error"] = ""
        rows.append(tuple(row[name] for name in RESULT_COLUMNS))
    return rows


def failed_row(reason: str) -> tuple:
    """The result columns of a run that failed: NaN values, its ``error``.

    Parameters
    ----------
    reason : str
        The error, as the row shows it.

    Returns
    -------
    tuple
        In RESULT_COLUMNS' order.
    """
    row = {name: np.nan for name in RESULT_COLUMNS}
    row.update(outcome="", ended_by="", error=reason)
    return tuple(row[name] for name in RESULT_COLUMNS)


def resolve_riders(spec) -> list[Rider]:
    """The riders of a study.

    Parameters
    ----------
    spec : str or sequence
        ``"all"`` (the shipped riders), ``"sample:N[:SEED]"`` (drawn from
        ANSUR II, rider_sample.py), or names / TOML files / Riders (a list
        or a comma-separated string).

    Returns
    -------
    list of Rider

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``riders`` (an empty entry or list), or the rider or sample
        spec that is not known or not valid.
    ~bikemodels.errors.FileFormatError
        For a rider file that cannot be read.
    """
    sample = _sample_spec(spec)
    if sample is not None:
        from .rider_sample import sample_riders
        return sample_riders(*sample)
    if isinstance(spec, str) and spec.strip() == "all":
        return [rider(name) for name in rider_names()]
    out = []
    for item in _items(spec, "riders"):
        if isinstance(item, Rider):
            out.append(item)
        elif isinstance(item, str) and item.endswith(".toml"):
            out.append(load_rider(item))
        else:
            out.append(rider(item))
    return out


def _sample_spec(spec):
    """(N, SEED) of a ``sample:N[:SEED]`` spec, None for any other."""
    if not (isinstance(spec, str) and spec.strip().startswith("sample:")):
        return None
    from .rider_sample import parse_sample
    return parse_sample(spec.strip())


def resolve_grips(spec) -> list[str]:
    """The grips of a study, each a name of ``tyre.grip_surfaces.GRIP_SURFACES``.

    Parameters
    ----------
    spec : str or sequence of str
        ``"all"``, or names (a list or a comma-separated string).

    Returns
    -------
    list of str

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``grips``: an unknown name, an empty entry or list.
    """
    if isinstance(spec, str) and spec.strip() == "all":
        return list(GRIP_SURFACES)
    grips = _items(spec, "grips")
    for grip in grips:
        if grip not in GRIP_SURFACES:
            raise ParameterError("grips", f"unknown grip {grip!r}; known: "
                                          f"{', '.join(GRIP_SURFACES)}")
    return grips


def resolve_speeds(speeds) -> list[float]:
    """The target speeds of a study (``bikemodels brake --speed``'s).

    Parameters
    ----------
    speeds : str or sequence of float
        Speeds [km/h], a list or a comma-separated string, each in
        (0, limits.MAX_SPEED] (converted to km/h).

    Returns
    -------
    list of float
        The speeds [km/h].

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``speeds``: none, not a number, or out of range.
    """
    if isinstance(speeds, str):
        speeds = _items(speeds, "speeds")
    try:
        values = [float(s) for s in speeds]
    except (TypeError, ValueError):
        raise ParameterError("speeds", f"must be numbers of km/h, got {speeds!r}") from None
    if not values:
        raise ParameterError("speeds", "no speed given")
    for v in values:
        if not (math.isfinite(v) and 0 < v <= MAX_SPEED * 3.6):
            raise ParameterError("speeds", f"each must lie in (0, {MAX_SPEED * 3.6:g}] km/h, "
                                           f"got {v:g}")
    return values


def pressure_specs(spec) -> list:
    """The single pressure inputs of a study, not read yet.

    Parameters
    ----------
    spec : str, PressureSeries or sequence
        ``SPEC[;SPEC...]`` as ``bikemodels brake --pressure`` takes it (each
        trapezoid field optionally a range ``LO..HI/N``, expanded by
        inputs.expand_pressure_specs), a list of such, or PressureSeries.

    Returns
    -------
    list
        One spec string (or PressureSeries) per single input.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``pressure``: no input, or a spec that is not valid.
    """
    items = [spec] if isinstance(spec, (str, PressureSeries)) else list(spec)
    out = []
    for item in items:
        out.extend([item] if isinstance(item, PressureSeries) else expand_pressure_specs(item))
    if not out:
        raise ParameterError("pressure", "no pressure input given")
    return out


def read_pressures(specs) -> list[tuple[str, PressureSeries]]:
    """Read each of the study's pressure inputs.

    Parameters
    ----------
    specs : list
        Spec strings or PressureSeries, as :func:`pressure_specs` returns.

    Returns
    -------
    list of (str, PressureSeries)
        (label, series) of each input; pressures in Pa, times in s.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        For a spec that is not valid.
    ~bikemodels.errors.FileFormatError
        For a pressure file that cannot be read (its line).
    """
    return [(s.name, s) if isinstance(s, PressureSeries) else (s, pressure_input(s))
            for s in specs]


def resolve_frames(spec) -> list[tuple[str, Frame | None]]:
    """The frames of a study.

    Parameters
    ----------
    spec : None, str or sequence
        None (the test bike scaled to each rider's frame size), or frame
        files / Frames (a list or a comma-separated string).

    Returns
    -------
    list of (str, Frame or None)
        (label, frame) of each; ("", None) for the scaled test bike.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``frames``: an empty entry or list.
    ~bikemodels.errors.FileFormatError
        For a frame file that cannot be read.
    """
    if spec is None:
        return [("", None)]
    items = _items(spec, "frames")
    return [(item.name, item) if isinstance(item, Frame) else (str(item), load_frame(item))
            for item in items]


def _items(spec, name) -> list:
    """A comma-separated string or a sequence, as a non-empty list."""
    if isinstance(spec, str):
        items = [s.strip() for s in spec.split(",")]
        if any(not s for s in items):
            raise ParameterError(name, f"empty entry in {spec!r}")
    else:
        try:
            items = list(spec)
        except TypeError:
            raise ParameterError(name, f"must be a list or a comma-separated string, "
                                       f"got {spec!r}") from None
    if not items:
        raise ParameterError(name, "none given: the study's grid is empty")
    return items


def pressure_rate(label: str) -> float:
    """The rise rate of a trapezoid pressure input (its first field).

    Parameters
    ----------
    label : str
        The input's label: a ``trapezoid:RATE,...`` spec or a file name.

    Returns
    -------
    float
        The rise rate [bar/s]; NaN for anything but a trapezoid.
    """
    if not label.startswith("trapezoid:"):
        return np.nan
    return float(label[len("trapezoid:"):].split(",")[0])


def study(riders="all", grips="all", speeds=(20.0,), pressures="trapezoid:700,100,1.0", *,
          frames=None, road=None, workers=None, scheduler=None, chunk=None, retries=3,
          progress=None) -> StudyResult:
    """Run every combination of riders x frames x grips x speeds x pressures.

    ``riders``: see :func:`resolve_riders`; ``grips``: "all" or names;
    ``speeds``: km/h; ``pressures``: ``SPEC[;SPEC...]`` as ``bikemodels
    brake --pressure`` takes it, each trapezoid field optionally a range
    ``LO..HI/N``; ``frames``: frame files (default the test bike scaled to
    each rider); ``road``: a road spec (``bump:...`` or a CSV file) for
    every run. ``workers``/``scheduler``: where to run (dask_runner);
    ``progress(done, total)`` as chunks finish.

    Parameters
    ----------
    riders : str or sequence, optional
        See :func:`resolve_riders`.
    grips : str or sequence of str, optional
        ``"all"`` or names (:func:`resolve_grips`).
    speeds : str or sequence of float, optional
        Target speeds [km/h], as ``bikemodels brake --speed``.
    pressures : str, PressureSeries or sequence, optional
        See :func:`pressure_specs`.
    frames : None, str or sequence, optional
        See :func:`resolve_frames`.
    road : str, optional
        A road spec (``bump:...`` or a CSV file) for every run.
    workers : int, optional
        Local Dask workers (None: in this process).
    scheduler : str, optional
        Address of a running Dask scheduler.
    chunk : int, optional
        Runs per task, 1 to 10,000; default :data:`CHUNK`, or more for a study
        of more than :data:`MAX_TASKS` x CHUNK runs (MAX_TASKS tasks).
    retries : int, optional
        Times a task lost with its worker is retried, 0 to 100.
    progress : callable, optional
        ``progress(done, total)``, called as chunks finish.

    Returns
    -------
    StudyResult
        One row per run; a run that failed is a row with its ``error``.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the argument that is not valid (``chunk``, ``retries``,
        ``riders``, ``grips``, ``speeds``, ``frames``, ``pressure``,
        ``workers``, ``scheduler``).
    ~bikemodels.errors.BikemodelsError
        For a study of more than MAX_RUNS runs (before anything runs).
    """
    check_cluster_options(workers, scheduler)
    for name, value, lo, hi in (("chunk", CHUNK if chunk is None else chunk, 1, 10_000),
                                ("retries", retries, 0, 100)):
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            raise ParameterError(name, f"must be an integer from {lo} to {hi}, got {value!r}")
    grip_list = resolve_grips(grips)
    speed_list = resolve_speeds(speeds)
    frame_list = resolve_frames(frames)
    # counted before the riders are drawn and the inputs read: a study too
    # large is refused at once
    sample = _sample_spec(riders)
    rider_list = resolve_riders(riders) if sample is None else None
    specs = pressure_specs(pressures)
    n_riders = sample[0] if sample is not None else len(rider_list)
    total = n_riders * len(frame_list) * len(grip_list) * len(speed_list) * len(specs)
    if total > MAX_RUNS:
        raise BikemodelsError(f"the study has {total:,} runs ({n_riders} riders x "
                              f"{len(frame_list)} frames x {len(grip_list)} grips x "
                              f"{len(speed_list)} speeds x {len(specs)} pressure "
                              f"inputs); at most {MAX_RUNS:,} (studies.MAX_RUNS)")
    redraws = 0
    if rider_list is None:
        from .rider_sample import draw_riders
        drawn = draw_riders(*sample)
        rider_list, redraws = drawn.riders, drawn.redraws
    pressure_list = read_pressures(specs)
    if road is None:
        road_label, road_profile = "", None
    else:
        from .road import road_input
        road_label, road_profile = str(road), road_input(road)
    runs = [StudyRun(r, f, f_label, g, s, p, p_label, road_profile, road_label)
            for r, (f_label, f), g, s, (p_label, p)
            in itertools.product(rider_list, frame_list, grip_list, speed_list, pressure_list)]
    if chunk is None:
        chunk = max(CHUNK, -(-len(runs) // MAX_TASKS))
    chunks = [runs[i:i + chunk] for i in range(0, len(runs), chunk)]
    t0 = time.perf_counter()
    outcome = run_tasks(run_chunk, [(c,) for c in chunks], workers=workers,
                        scheduler=scheduler, retries=retries, progress=progress)
    failures = {f.index: f.reason for f in outcome.failures}
    rows = []
    for k, c in enumerate(chunks):
        part = outcome.results[k]
        rows.extend(part if part is not None else [failed_row(failures[k])] * len(c))
    return StudyResult(_table(runs, rows), time.perf_counter() - t0, outcome.where, runs,
                       sampled=sample is not None, redraws=redraws)


def _table(runs, rows) -> pd.DataFrame:
    inputs = pd.DataFrame({
        "rider": [r.rider.name for r in runs],
        "sex": [r.rider.sex for r in runs],
        "stature": [r.rider.stature for r in runs],
        "mass": [r.rider.mass for r in runs],
        "frame": [r.frame_label for r in runs],
        "frame_size": [r.rider.frame_size if r.frame is None else r.frame.frame_size
                       for r in runs],
        "grip": [r.grip for r in runs],
        "speed_kmh": [r.speed_kmh for r in runs],
        "pressure": [r.pressure_label for r in runs],
        "pressure_rate": [pressure_rate(r.pressure_label) for r in runs],
        "road": [r.road_label for r in runs],
    })
    results = pd.DataFrame(rows, columns=RESULT_COLUMNS)
    return pd.concat([inputs, results], axis=1)
