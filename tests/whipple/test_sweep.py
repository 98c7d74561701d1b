"""Parameter sweeps: equal to the eigenvalue route, the same on a Dask cluster, robust to a dying worker."""
import numpy as np
import pandas as pd
import pytest

from bikemodels.whipple import Whipple, stability
from bikemodels.whipple.sweep import sweep
from tests.whipple.sweep_faults import FailChunkAt, KillWorkerOnce

AXES = {"rcR": np.linspace(0.0, 0.6, 4), "rcF": np.linspace(0.0, 0.04, 3)}  # rollers included
SPEEDS = np.linspace(0.0, 10.0, 201)


@pytest.fixture(scope="module")
def in_process():
    return sweep(AXES, SPEEDS, chunk=3)


def test_sweep_equals_eigenvalue_route(in_process):
    fine = np.linspace(0.0, 10.0, 1001)
    for _, row in in_process.frame.iterrows():
        bike = Whipple().with_crowns(row["rcR"], row["rcF"])
        res = bike.stability(fine)
        for ours, ref in ((row["weave_speed"], res.weave_speed),
                          (row["capsize_speed"], res.capsize_speed)):
            assert (np.isnan(ours) and ref is None) or ours == pytest.approx(ref, abs=1e-8)
        widest = max((hi - lo for lo, hi in res.stable_ranges), default=0.0)
        assert row["stable_width"] == pytest.approx(widest, abs=1e-8)
        m = bike.linear_matrices()
        ev = stability.eigenvalues(m.M, m.C1, m.K0, m.K2, m.g, SPEEDS)
        assert row["max_real"] == pytest.approx(ev.real.max(), abs=1e-12)


def test_two_worker_cluster_equals_in_process_even_when_a_worker_dies(in_process, tmp_path):
    """The first chunk kills its worker process once (an injected task); Dask
    reruns it elsewhere and the table is identical to the in-process one."""
    marker = tmp_path / "died"
    seen = []
    res = sweep(AXES, SPEEDS, chunk=3, workers=2, progress=lambda d, n: seen.append((d, n)),
                task=KillWorkerOnce(marker))
    assert marker.exists()  # a worker really died
    assert res.where == "local cluster of 2 workers"
    pd.testing.assert_frame_equal(res.frame, in_process.frame, check_exact=True)
    assert seen[-1] == (4, 4) and len(seen) == 4


def test_existing_scheduler_keeps_finished_chunks_when_one_always_fails(in_process):
    """--scheduler ADDRESS: the chunk at rcR = 0.6 fails on every try (an
    injected task); after its retries its rows are NaN and listed, every
    other row equals the in-process table."""
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        res = sweep(AXES, SPEEDS, chunk=3, scheduler=cluster.scheduler_address, retries=1,
                    task=FailChunkAt(0.6))
    assert res.where.startswith("scheduler ")
    assert [(lo, hi) for lo, hi, _ in res.failed] == [(9, 12)]
    assert "injected failure" in res.failed[0][2]
    ok = res.frame.index < 9
    pd.testing.assert_frame_equal(res.frame[ok], in_process.frame[ok], check_exact=True)
    assert res.frame.loc[~ok, "weave_speed"].isna().all()


@pytest.mark.parametrize("kwargs", [
    {"chunk": 0}, {"chunk": 2.5}, {"retries": -1}, {"speeds": "fast"},
    {"speeds": np.linspace(0, 1e4, 11)}, {"speeds": np.linspace(0, 10, 200_001)},
    {"vary": {"rcR": "abc"}}, {"vary": 5}, {"vary": [5]}, {"vary": {"rcR": np.zeros(6_000_000)}},
    {"vary": "rcR=0:0.3:1"}, {"parameters": "benchmark"}, {"scheduler": ""},
])
def test_api_refuses_with_a_named_error(kwargs):
    """One BikemodelsError (was: raw ValueError, TypeError, MemoryError)."""
    from bikemodels.errors import BikemodelsError
    args = {"vary": {"rcR": [0.0, 0.1]}, **kwargs}
    with pytest.raises(BikemodelsError):
        sweep(args.pop("vary"), **args)
