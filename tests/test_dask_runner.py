"""The shared task runner: every result back in order, in-process or on Dask,
even when a worker dies mid-run; failures kept apart; a named error for a bad cluster.

The tasks are module-level here so that Dask pickles them by reference and
its worker processes (started with this process's sys.path, which holds the
checkout root) import them from ``tests.test_dask_runner``.
"""
import os

import pytest

from bikemodels import dask_runner
from bikemodels.dask_runner import RunOutcome, TaskFailure, check_cluster_options, run_tasks
from bikemodels.errors import BikemodelsError

ARGUMENTS = [(k, k + 1) for k in range(6)]


def product_or_fail(a, b):
    """a * b, except that a == 3 raises on every try."""
    if a == 3:
        raise RuntimeError("injected failure at a = 3")
    return a * b


class KillWorkerOnce:
    """a * b, except that the first call of all kills its worker process (as
    a crash would); creating ``marker`` records that it fired."""

    def __init__(self, marker):
        self.marker = os.fspath(marker)

    def __call__(self, a, b):
        try:  # O_EXCL: one call wins, even with two workers starting at once
            os.close(os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        except FileExistsError:
            return a * b
        os._exit(1)


def test_in_process_keeps_order_and_every_other_result_when_one_fails():
    seen = []
    outcome = run_tasks(product_or_fail, ARGUMENTS, progress=lambda d, n: seen.append((d, n)))
    assert isinstance(outcome, RunOutcome) and outcome.where == "in-process"
    assert outcome.results == [0, 2, 6, None, 20, 30]
    assert outcome.failures == [TaskFailure(3, "RuntimeError: injected failure at a = 3")]
    assert seen == [(k, 6) for k in range(1, 7)]


def test_local_cluster_returns_every_result_although_a_worker_died(tmp_path, monkeypatch):
    """The first task kills its worker; Dask reschedules it on a live worker
    and every product comes back, in argument order. Two tasks in flight at
    a time, so the rest are submitted as results come back."""
    monkeypatch.setattr(dask_runner, "IN_FLIGHT_PER_THREAD", 1)
    monkeypatch.setattr(dask_runner, "MIN_IN_FLIGHT", 1)
    assert dask_runner.in_flight(2) == 2 < len(ARGUMENTS)
    marker = tmp_path / "died"
    seen = []
    outcome = run_tasks(KillWorkerOnce(marker), ARGUMENTS, workers=2,
                        progress=lambda d, n: seen.append((d, n)))
    assert marker.exists()  # a worker really died
    assert outcome.where == "local cluster of 2 workers"
    assert outcome.results == [a * b for a, b in ARGUMENTS]
    assert outcome.failures == []
    assert seen == [(k, 6) for k in range(1, 7)]


def test_unreachable_scheduler_is_a_named_error():
    with pytest.raises(BikemodelsError, match=r"--scheduler tcp://127\.0\.0\.1:9: cannot connect"):
        run_tasks(product_or_fail, ARGUMENTS, scheduler="tcp://127.0.0.1:9", connect_timeout="1s")


@pytest.mark.parametrize("workers, scheduler, message", [
    (2, "tcp://127.0.0.1:8786", "not both"),
    (0, None, "--workers must be an integer from 1 to 256"),
    (2.5, None, "--workers must be an integer"),
    (True, None, "--workers must be an integer"),
    (None, "  ", "--scheduler must be an address"),
    (None, 8786, "--scheduler must be an address"),
])
def test_bad_cluster_options_are_refused_by_name(workers, scheduler, message):
    with pytest.raises(BikemodelsError, match=message):
        check_cluster_options(workers, scheduler)
    with pytest.raises(BikemodelsError, match=message):
        run_tasks(product_or_fail, ARGUMENTS, workers=workers, scheduler=scheduler)
