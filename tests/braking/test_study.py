"""braking.study: the grid of runs, pressure ranges, sampled riders, a dying
Dask worker losing no row, and bad input refused by name."""
import os
import signal

import numpy as np
import pandas as pd
import pytest

from bikemodels import braking
from bikemodels.braking.inputs import expand_pressure_specs
from bikemodels.braking.parameters import assemble
from bikemodels.braking.rider_sample import (MARKET_FRAME_SIZES, draw_riders, frame_size_for,
                                             sample_riders)
from bikemodels.braking.riders import rider, rider_names
from bikemodels.braking.studies import OUTCOMES
from bikemodels.errors import BikemodelsError

RUNS = dict(riders="female_p50,male_p50", grips="good", speeds=[15],
            pressures="trapezoid:200..1400/2,60,1.0")


@pytest.fixture(scope="module")
def in_process():
    return braking.study(**RUNS)


def test_the_grid_is_every_combination_in_order(in_process):
    table = in_process.frame
    assert in_process.where == "in-process"
    assert list(zip(table["rider"], table["pressure_rate"])) == [
        ("female_p50", 200.0), ("female_p50", 1400.0), ("male_p50", 200.0), ("male_p50", 1400.0)]
    assert (table["error"] == "").all() and table["outcome"].isin(OUTCOMES).all()


def test_a_faster_pressure_rise_stops_sooner_and_pitches_harder(in_process):
    """Physics: the faster ramp reaches the same level earlier, so the bike
    stops in a shorter distance and pitches faster."""
    for _, rows in in_process.frame.groupby("rider"):
        slow, fast = rows.iloc[0], rows.iloc[1]
        assert slow["ended_by"] == fast["ended_by"] == "standstill"
        assert fast["stopping_distance"] < slow["stopping_distance"]
        assert fast["peak_pitch_rate"] > slow["peak_pitch_rate"]


# ~5 s on 2 cores, nearly all the cluster's start and its workers importing
# the model, which no smaller study saves; the default suite kills a worker
# of the shared runner (tests/test_dask_runner.py), in 2-3 s
@pytest.mark.slow
def test_two_workers_return_every_row_although_a_worker_is_killed_mid_run(in_process):
    """A worker process is killed (SIGKILL) when the first run is back; Dask
    reruns what it held and the table equals the in-process one."""
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=50) as cluster, \
            Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
        killed = []

        def kill_one(done, total):
            if not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])

        res = braking.study(**RUNS, scheduler=cluster.scheduler_address, chunk=1,
                            progress=kill_one)
    assert killed
    with pytest.raises(ProcessLookupError):
        os.kill(killed[0], 0)  # it really died
    columns = [c for c in res.frame.columns if c != "wall_time"]
    pd.testing.assert_frame_equal(res.frame[columns], in_process.frame[columns],
                                  check_exact=True)


def test_a_large_study_gets_larger_chunks_and_the_same_rows(in_process, monkeypatch):
    """Above MAX_TASKS x CHUNK runs the chunks grow so that there are at most
    MAX_TASKS tasks (the client's cost is per task); the rows stay the same."""
    from bikemodels.braking import studies

    monkeypatch.setattr(studies, "CHUNK", 1)
    monkeypatch.setattr(studies, "MAX_TASKS", 2)
    totals = []
    res = braking.study(**RUNS, progress=lambda done, total: totals.append(total))
    assert set(totals) == {2}  # 4 runs in 2 tasks, not 4
    columns = [c for c in res.frame.columns if c != "wall_time"]
    pd.testing.assert_frame_equal(res.frame[columns], in_process.frame[columns])


def test_pressure_ranges_expand_to_specs_that_read_back_exactly():
    specs = expand_pressure_specs("trapezoid:300..1500/13,100,1.0")
    assert len(specs) == 13 and specs[0] == "trapezoid:300,100,1.0"
    rates = [float(s.split(":")[1].split(",")[0]) for s in specs]
    assert rates == list(np.linspace(300, 1500, 13))
    both = expand_pressure_specs("trapezoid:300..400/2,80..100/3,1.0;trapezoid:700,100,1.0")
    assert both[:3] == ["trapezoid:300,80,1.0", "trapezoid:300,90,1.0", "trapezoid:300,100,1.0"]
    assert len(both) == 7 and both[-1] == "trapezoid:700,100,1.0"
    assert expand_pressure_specs("trapezoid:0.1..0.3/3,1,1")[1] == "trapezoid:0.2,1,1"


def test_sampled_riders_reproduce_the_shipped_percentiles_and_repeat_by_seed():
    riders = sample_riders(20000, seed=5)
    assert sample_riders(200, seed=5) == sample_riders(200, seed=5)
    assert sample_riders(200, seed=5) != sample_riders(200, seed=6)
    for sex in ("male", "female"):
        mine = [r for r in riders if r.sex == sex]
        assert abs(len(mine) / len(riders) - 0.5) < 0.02
        for key in ("stature", "mass", "inseam"):
            values = np.array([getattr(r, key) for r in mine])
            shipped = [getattr(rider(f"{sex}_p{p}"), key) for p in (5, 50, 95)]
            # percentiles of ~10,000 draws: within ~2 % of the survey's
            assert np.percentile(values, [5, 50, 95]) == pytest.approx(shipped, rel=0.02)
        assert {r.frame_size for r in mine} <= set(MARKET_FRAME_SIZES)


def test_the_sizing_rule_gives_table_1_frames_for_the_shipped_riders():
    """0.66 x inseam, nearest Table 1 size: the paper's allocation, except
    the 5th percentile man (the paper chose 50 cm for 50.9 cm)."""
    for name in rider_names():
        r = rider(name)
        if name in ("male_p5", "test_rider"):  # the test bike is as measured
            continue
        assert frame_size_for(r.inseam) == r.frame_size, name
    assert frame_size_for(rider("male_p5").inseam) == 0.51


def test_a_study_of_sampled_riders():
    res = braking.study("sample:2:11", "worst", [15], "trapezoid:300,60,0.5")
    assert list(res.frame["rider"]) == ["sample11_0", "sample11_1"]
    drawn = sample_riders(2, seed=11)
    assert list(res.frame["stature"]) == [r.stature for r in drawn]


def test_a_drawn_rider_who_cannot_reach_the_pedals_is_drawn_again():
    """Seed 26's 12 riders: number 5's first draw (a long inseam on short de
    Leva legs) could not reach the pedals; it is drawn again, so all 12 sit
    on their bike and the count says so."""
    drawn = draw_riders(12, seed=26)
    assert drawn.redraws >= 1
    assert len(drawn.riders) == 12
    for r in drawn.riders:
        assemble(r)  # raises ParameterError('saddle_height') for one that cannot sit
    assert draw_riders(12, seed=26) == drawn  # the redraws too repeat by seed


def test_a_study_of_sampled_riders_reports_its_redraws():
    res = braking.study("sample:12:26", "worst", [15], "trapezoid:300,60,0.5")
    assert res.redraws >= 1 and res.failed.empty


@pytest.mark.parametrize("kwargs, message", [
    ({"riders": "nobody"}, "unknown rider 'nobody'"),
    ({"riders": []}, "grid is empty"),
    ({"riders": "sample:0"}, "sample size"),
    ({"riders": "sample:x:1"}, "whole numbers"),
    ({"grips": "icy"}, "unknown grip 'icy'"),
    ({"grips": ""}, "empty entry"),
    ({"speeds": []}, "no speed"),
    ({"speeds": [0]}, "speeds"),
    ({"speeds": "fast"}, "must be numbers"),
    ({"pressures": "trapezoid:300..1500,100,1"}, "LO..HI/N"),
    ({"pressures": "trapezoid:300..100/3,100,1"}, "LO <= HI"),
    ({"pressures": "no_such.csv"}, "no such file"),
    ({"frames": ["no_such_frame.toml"]}, "no such file"),
    ({"riders": "all", "grips": "all", "speeds": list(range(1, 41)),
      "pressures": "trapezoid:100..1500/1000,100,1"}, "1,120,000 runs"),
    ({"workers": 2, "scheduler": "tcp://127.0.0.1:8786"}, "not both"),
    ({"chunk": 0}, "chunk"),
])
def test_bad_input_is_a_named_error_before_any_run(kwargs, message):
    args = {**RUNS, **kwargs}
    with pytest.raises(BikemodelsError, match=message):
        braking.study(args.pop("riders"), args.pop("grips"), args.pop("speeds"),
                      args.pop("pressures"), **args)
