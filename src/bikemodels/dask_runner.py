"""Run independent tasks in this process or on Dask, keeping every result that comes back.

    >>> outcome = run_tasks(evaluate_chunk, [(a, b), (c, d)], workers=2)
    >>> outcome.results        # results[k] = evaluate_chunk(*arguments[k]), None where k failed
    >>> outcome.failures       # [TaskFailure(index, reason), ...]

Shared by ``bikemodels sweep`` and ``bikemodels brake-study``. In this
process when neither ``workers`` nor ``scheduler`` is given; on a local
cluster of ``workers`` single-threaded worker processes; or on a running
scheduler. Results are taken as tasks finish (a later failure loses
nothing finished). A task whose worker dies is rescheduled by Dask (its
``distributed.scheduler.allowed-failures``), one that raises is retried
``retries`` times, and one that still fails is a :class:`TaskFailure` while
every other result is kept.

Each task's arguments travel with the task, never scattered
(``client.scatter``): scattered data lives on one worker only, and a worker
that died took it along, failing every task that needed it. At most
:func:`in_flight` tasks are submitted at a time, the next as one finishes:
the client and the scheduler hold a window of tasks, not a study of 10^5
(each task's state and pickled arguments, a few kB, for the whole run).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .errors import BikemodelsError

MAX_WORKERS = 256
#: Tasks submitted per worker thread ahead of the results: enough to keep
#: every thread busy while a result travels back and the next is sent.
IN_FLIGHT_PER_THREAD = 4
MIN_IN_FLIGHT = 256  # a scheduler whose workers are still joining gets this many


@dataclass
class TaskFailure:
    """Task ``index`` failed (after its retries on Dask); ``reason``: 'ExceptionType: message'."""

    index: int
    reason: str


@dataclass
class RunOutcome:
    """``results[k]``: what task k returned, None where it failed (listed in
    ``failures``, by index); ``where``: 'in-process', 'local cluster of N
    workers' or 'scheduler ADDRESS'."""

    results: list
    failures: list[TaskFailure] = field(default_factory=list)
    where: str = "in-process"


def check_cluster_options(workers, scheduler) -> None:
    """Refuse a bad ``workers``/``scheduler`` pair with the CLI's option names.

    Parameters
    ----------
    workers : int or None
        Local worker processes, 1 to MAX_WORKERS.
    scheduler : str or None
        A scheduler's address (``tcp://HOST:PORT``); not with ``workers``.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Naming ``--workers`` or ``--scheduler``: both given, or one not valid.
    """
    if workers is not None and scheduler is not None:
        raise BikemodelsError("give --workers or --scheduler, not both")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= MAX_WORKERS):
        raise BikemodelsError(f"--workers must be an integer from 1 to {MAX_WORKERS}, "
                              f"got {workers!r}")
    if scheduler is not None and not (isinstance(scheduler, str) and scheduler.strip()):
        raise BikemodelsError(f"--scheduler must be an address like tcp://HOST:PORT, "
                              f"got {scheduler!r}")


def run_tasks(task, arguments, *, workers=None, scheduler=None, retries=3, progress=None,
              connect_timeout="5s") -> RunOutcome:
    """``task(*arguments[k])`` for every k; see the module docstring.

    ``task`` must be picklable by reference on Dask (a module-level function
    or an instance of a module-level class the workers can import).
    ``progress(done, total)`` is called as tasks finish. ``connect_timeout``:
    how long to try reaching ``scheduler`` before giving up.

    Parameters
    ----------
    task : callable
        What each task runs.
    arguments : iterable of sequence
        The arguments of each task.
    workers : int, optional
        Local Dask workers, single-threaded processes (None: in this process
        unless ``scheduler``).
    scheduler : str, optional
        Address of a running Dask scheduler.
    retries : int, optional
        Times a task that raises is retried on Dask, 0 to 100.
    progress : callable, optional
        ``progress(done, total)``, called as tasks finish.
    connect_timeout : str, optional
        Dask's time-out for reaching ``scheduler`` (e.g. ``"5s"``).

    Returns
    -------
    RunOutcome
        Every result that came back, by index; the failures apart.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Naming ``--workers``, ``--scheduler`` or ``retries`` when not valid,
        when Dask is not installed, or when the scheduler cannot be reached.
    """
    check_cluster_options(workers, scheduler)
    if isinstance(retries, bool) or not isinstance(retries, int) or not 0 <= retries <= 100:
        raise BikemodelsError(f"retries must be an integer from 0 to 100, got {retries!r}")
    arguments = [tuple(a) for a in arguments]
    progress = progress or (lambda done, total: None)
    if workers is None and scheduler is None:
        return _in_process(task, arguments, progress)
    return _on_dask(task, arguments, workers, scheduler, retries, progress, connect_timeout)


def _in_process(task, arguments, progress):
    outcome = RunOutcome([None] * len(arguments))
    for k, args in enumerate(arguments):
        try:
            outcome.results[k] = task(*args)
        except Exception as exc:  # noqa: BLE001 - one failed task, as on Dask: keep the rest
            outcome.failures.append(TaskFailure(k, _reason(exc)))
        progress(k + 1, len(arguments))
    return outcome


def _on_dask(task, arguments, workers, scheduler, retries, progress, connect_timeout):
    try:
        from dask.distributed import Client, as_completed
    except ImportError as exc:
        raise BikemodelsError("--workers/--scheduler need Dask: "
                              "pip install 'bikemodels[sweep]'") from exc
    cluster = None
    try:
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout=connect_timeout)
            # any failure here is one of the address: OSError, TimeoutError,
            # ValueError (port 'abc'), AssertionError (port 99999) seen
            except Exception as exc:  # noqa: BLE001
                raise BikemodelsError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
            where = f"scheduler {scheduler}"
        else:
            cluster = local_cluster(workers)
            client = Client(cluster)
            where = f"local cluster of {workers} workers"
        with client:
            outcome = RunOutcome([None] * len(arguments), where=where)
            queue = iter(enumerate(arguments))
            futures = {}
            running = as_completed()

            def submit_next():
                item = next(queue, None)
                if item is not None:
                    fut = client.submit(task, *item[1], retries=retries, pure=False)
                    futures[fut] = item[0]
                    running.add(fut)

            for _ in range(in_flight(sum(client.nthreads().values()))):
                submit_next()
            done = 0
            for fut in running:
                k = futures.pop(fut)  # dropped: the cluster may forget it once read
                try:
                    outcome.results[k] = fut.result()
                except Exception as exc:  # noqa: BLE001 - failed after its retries: keep the rest
                    outcome.failures.append(TaskFailure(k, _reason(exc)))
                submit_next()
                done += 1
                progress(done, len(arguments))
        outcome.failures.sort(key=lambda f: f.index)
        return outcome
    finally:
        if cluster is not None:
            cluster.close()


def in_flight(threads: int) -> int:
    """How many tasks are submitted ahead of the results.

    Parameters
    ----------
    threads : int
        Worker threads of the cluster.

    Returns
    -------
    int
        IN_FLIGHT_PER_THREAD per thread, at least MIN_IN_FLIGHT: enough to keep
        every worker busy, few enough that a large study never sits whole in
        the client and the scheduler.
    """
    return max(IN_FLIGHT_PER_THREAD * threads, MIN_IN_FLIGHT)


#: Dask settings of the local cluster. No statistical profiler in the
#: workers: it serves the dashboard (off here) and cost ~10 % of a braking
#: run's CPU. The event loop's tick (a blocked-loop diagnostic, every 20 ms),
#: the workers' memory check (100 ms) and the system monitor (500 ms, the
#: dashboard's figures) at 1 s, 1 s and 5 s: an idle 2-worker cluster then
#: costs ~0.014 instead of ~0.08 of a core (client and workers, getrusage
#: over 6 s idle), a share the runs on 2 cores got back.
LOCAL_CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
}


def local_cluster(workers: int):
    """The LocalCluster of ``--workers N``.

    Parameters
    ----------
    workers : int
        Single-threaded worker processes to start.

    Returns
    -------
    dask.distributed.LocalCluster
        Started with :data:`LOCAL_CLUSTER_CONFIG` (passed on to its workers),
        no dashboard; the caller closes it.
    """
    import dask
    from dask.distributed import LocalCluster
    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address=None, silence_logs=50)


def _reason(exc):
    return f"{type(exc).__name__}: {exc}"
