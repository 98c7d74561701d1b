"""Braking studies (issue 21): the paper's matrix and a Monte Carlo of sampled riders, in-process against 2 local Dask workers.

(a) The paper's validation matrix: the 7 shipped riders x 4 grips x 4
    speeds (15, 20, 25, 30 km/h) = 112 runs of ``trapezoid:700,100,1.0``
    (700 bar/s to 100 bar, held 1 s): wall time of braking.study in this
    process and on a local cluster of 2 single-threaded workers (the
    cluster's start timed apart), and the cost per run against one
    braking.run of the test rider (good grip, 20 km/h) on a model built in
    the call and on a model built before.
(b) A Monte Carlo of N riders drawn by ``sample:N`` (good grip, 20 km/h, the
    same input): in-process against 2 workers, and the peak resident memory
    (ru_maxrss) of the client process (with LocalCluster's scheduler, which
    runs in it); each case runs in a fresh subprocess, so the peak is that
    case's alone. Both after a warm-up run in each process (the imports).

    .venv/bin/python -m bench.bench_study [--riders N]   (after make install)
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

from bench.installed import require_installed_package
from bench.paths import ROOT

PRESSURE = "trapezoid:700,100,1.0"
SPEEDS = [15, 20, 25, 30]
#: Riders of the Monte Carlo: 10,000 take ~7-15 minutes in one process on
#: the shared 2-core machine (~0.04-0.09 s a run), too long for make bench;
#: the number is printed with the result (--riders 10000 for the issue's).
RIDERS = 1000


def _cluster(workers):
    """A cluster as dask_runner starts one for --workers (its profiler off)."""
    import dask
    from dask.distributed import LocalCluster
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address=None, silence_logs=50)


def warm_up():
    """One run, in the process that calls it: the imports and first-call set-up
    a study pays once per process (a fresh worker's first task pays them)."""
    from bikemodels import braking
    braking.study("test_rider", "good", [20], PRESSURE)


def cpu_seconds():
    """User + system CPU seconds of the calling process so far."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def case(name, riders):
    """One case in this (fresh) process: its wall times and peak memory, as JSON.
    In-process: after a warm-up run; on 2 workers: the first study on a
    cluster just started (its workers import the package in it: 'cold'),
    then one on workers warmed up ('warm')."""
    from bikemodels import braking

    out = {}
    if name.startswith("matrix"):
        args = ("all", "all", SPEEDS, PRESSURE)
    else:
        args = (f"sample:{riders}:1", "good", [20], PRESSURE)
    if name.endswith("in-process"):
        warm_up()
        start, cpu = time.perf_counter(), cpu_seconds()
        res = braking.study(*args)
        out["wall"] = time.perf_counter() - start
        out["cpu"] = cpu_seconds() - cpu
    else:
        from dask.distributed import Client
        start = time.perf_counter()
        with _cluster(2) as cluster, Client(cluster) as client:
            out["cluster_start"] = time.perf_counter() - start
            if name.startswith("matrix"):
                start = time.perf_counter()
                braking.study(*args, scheduler=cluster.scheduler_address)
                out["cold"] = time.perf_counter() - start
            client.run(warm_up)
            workers_cpu = sum(client.run(cpu_seconds).values())
            start, cpu = time.perf_counter(), cpu_seconds()
            res = braking.study(*args, scheduler=cluster.scheduler_address)
            out["wall"] = time.perf_counter() - start
            out["client_cpu"] = cpu_seconds() - cpu
            out["cpu"] = sum(client.run(cpu_seconds).values()) - workers_cpu
    out["runs"] = len(res.frame)
    out["failed"] = int((res.frame["error"] != "").sum())
    out["outcomes"] = res.frame["outcome"].value_counts().to_dict()
    out["sum_run_wall"] = float(res.frame["wall_time"].sum())
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps(out))


def single_run():
    """Seconds of one braking.run: on a model built in the call, and on one built before."""
    from bikemodels import braking

    def fresh():
        model = braking.BrakingModel(braking.assemble("test_rider", grip="good"))
        return braking.run(model, braking.Manoeuvre(20 / 3.6, braking.pressure_input(PRESSURE)))

    fresh()  # imports, first-call set-up
    model = braking.BrakingModel(braking.assemble("test_rider", grip="good"))
    manoeuvre = braking.Manoeuvre(20 / 3.6, braking.pressure_input(PRESSURE))
    best = {"built in the call": float("inf"), "built before": float("inf")}
    for _ in range(5):  # interleaved, best of 5
        start = time.perf_counter()
        fresh()
        best["built in the call"] = min(best["built in the call"], time.perf_counter() - start)
        start = time.perf_counter()
        braking.run(model, manoeuvre)
        best["built before"] = min(best["built before"], time.perf_counter() - start)
    return best


def _in_subprocess(name, riders):
    proc = subprocess.run([sys.executable, "-m", "bench.bench_study", "--case", name,
                           "--riders", str(riders)], cwd=ROOT, capture_output=True, text=True,
                          env=dict(os.environ, PYTHONUNBUFFERED="1"))
    if proc.returncode != 0:
        raise SystemExit(f"bench_study: case {name} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--riders", type=int, default=RIDERS,
                        help=f"riders of the Monte Carlo (default {RIDERS})")
    parser.add_argument("--case", help=argparse.SUPPRESS)  # one case, in its subprocess
    args = parser.parse_args(argv)
    require_installed_package()
    if args.case:
        case(args.case, args.riders)
        return 0
    print("=" * 78)
    print("bench_study: braking studies, in-process against 2 local Dask workers")
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"machine: {os.cpu_count()} CPUs, load average {load}")
    print("=" * 78, flush=True)

    single = single_run()
    print("\n(a) the paper's matrix: 7 riders x 4 grips x 4 speeds, " + PRESSURE)
    matrix = {name: _in_subprocess(name, 0) for name in ("matrix in-process", "matrix 2 workers")}
    for name, r in matrix.items():
        extra = (f" warm; cold (first study on a new cluster) {r['cold']:.2f} s, + "
                 f"{r['cluster_start']:.1f} s starting the cluster") if "cold" in r else ""
        print(f"  {name:18s} {r['runs']} runs in {r['wall']:6.2f} s{extra}")
        print(f"  {'':18s} {r['wall'] / r['runs'] * 1e3:6.1f} ms a run, braking.run's own "
              f"wall time summed {r['sum_run_wall']:.2f} s, {r['failed']} failed")
        print(f"  {'':18s} CPU {r['cpu'] / r['runs'] * 1e3:.1f} ms a run"
              + (f" in the workers, + {r['client_cpu']:.2f} s in the client (and its "
                 f"scheduler)" if "client_cpu" in r else ""))
    inproc, dask = matrix["matrix in-process"], matrix["matrix 2 workers"]
    print(f"  2 workers against in-process: {inproc['wall'] / dask['wall']:.2f}x")
    print(f"  outcomes: {inproc['outcomes']}")
    for label, seconds in single.items():
        print(f"  one braking.run (test rider, good, 20 km/h), model {label}: "
              f"{seconds * 1e3:5.1f} ms; a matrix run in-process costs "
              f"{inproc['wall'] / inproc['runs'] / seconds:.2f}x that")
    print(f"  (the matrix's runs differ: lock-ups roll on to the input's end; in-process "
          f"the study costs {inproc['wall'] / inproc['sum_run_wall']:.2f}x its runs' "
          f"own braking.run time)")

    print(f"\n(b) Monte Carlo: {args.riders} sampled riders (sample:{args.riders}:1), "
          f"good grip, 20 km/h, {PRESSURE}")
    mc = {name: _in_subprocess(name, args.riders) for name in ("mc in-process", "mc 2 workers")}
    for name, r in mc.items():
        extra = f" (warm; + {r['cluster_start']:.1f} s starting the cluster)" \
            if "cluster_start" in r else ""
        print(f"  {name:18s} {r['runs']} runs in {r['wall']:6.1f} s{extra}, client peak "
              f"memory {r['peak_rss_mb']:.0f} MB, {r['failed']} failed")
        print(f"  {'':18s} CPU {r['cpu'] / r['runs'] * 1e3:.1f} ms a run"
              + (f" in the workers, + {r['client_cpu']:.2f} s in the client"
                 if "client_cpu" in r else ""))
    speedup = mc["mc in-process"]["wall"] / mc["mc 2 workers"]["wall"]
    print(f"  2 workers against in-process: {speedup:.2f}x (target >= 1.8x on 2 cores; "
          f"load average now {os.getloadavg()[0]:.1f})")
    print(f"  outcomes: {mc['mc in-process']['outcomes']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
