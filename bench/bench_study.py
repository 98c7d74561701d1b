"""Braking studies (issue 21): the paper's matrix and a Monte Carlo of sampled riders, in-process against 2 local Dask workers, side by side.

(a) The paper's validation matrix: the 7 shipped riders x 4 grips x 4
    speeds (15, 20, 25, 30 km/h) = 112 runs of ``trapezoid:700,100,1.0``
    (700 bar/s to 100 bar, held 1 s): the start of a local cluster of 2
    single-threaded workers as --workers 2 starts it (dask_runner.local_cluster)
    and the first study on it ('cold': its workers import the package), then
    ROUNDS rounds of braking.study in this process and on those workers
    ('warm'), interleaved, the best of each kept; and the cost per run against one braking.run of the test rider (good grip,
    20 km/h) on a model built in the call and on a model built before.
(b) A Monte Carlo of N riders drawn by ``sample:N`` (good grip, 20 km/h, the
    same input): in-process and on 2 warm workers, one after the other in the
    same process.

Each case runs in one fresh subprocess, so both sides of a ratio share the
machine's load of the moment (it is shared with other jobs). Printed for
each study: wall time; CPU seconds per run, in this process and summed over
the workers (getrusage; on a loaded machine the wall time waits for a core,
the CPU time does not); and the client's peak resident memory during the
study (psutil, sampled every 20 ms; the client holds LocalCluster's
scheduler, so both sides' figure includes Dask's) and its growth in the study.
Printed first: how many times one process's throughput two processes of
pure CPU work get at the moment (parallel_capacity), the bound of every
2-worker ratio here. All after a warm-up run in each process (the imports).

    .venv/bin/python -m bench.bench_study [--riders N]   (after make install)
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import threading
import time

from bench.installed import require_installed_package
from bench.paths import ROOT

PRESSURE = "trapezoid:700,100,1.0"
SPEEDS = [15, 20, 25, 30]
#: Riders of the Monte Carlo: 10,000 take ~5-10 minutes in one process on
#: the shared 2-core machine (~0.03-0.06 s a run), too long for make bench;
#: the number is printed with the result (--riders 10000 for the issue's).
RIDERS = 1000
ROUNDS = 3  # of the matrix, each side


def warm_up():
    """One run, in the process that calls it: the imports and first-call set-up
    a study pays once per process (a fresh worker's first task pays them)."""
    from bikemodels import braking
    braking.study("test_rider", "good", [20], PRESSURE)


def cpu_seconds():
    """User + system CPU seconds of the calling process so far."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


class PeakMemory:
    """The largest resident set of this process while in the block [MB]."""

    def __enter__(self):
        import psutil  # a dependency of distributed
        self._process, self._stop = psutil.Process(), threading.Event()
        self.start = self.peak = self._process.memory_info().rss / 2 ** 20
        self._thread = threading.Thread(target=self._sample, daemon=True)
        self._thread.start()
        return self

    def _sample(self):
        while True:
            self.peak = max(self.peak, self._process.memory_info().rss / 2 ** 20)
            if self._stop.wait(0.02):
                return

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def spin(n=3_000_000):
    """Pure CPU work (~0.3 s): the unit of parallel_capacity."""
    total = 0
    for k in range(n):
        total += k & 7
    return total


def parallel_capacity(rounds=3):
    """How many times one process's throughput two processes get at the
    moment: the same spin in one process, then in two at once (each its
    own pre-started process), best of ``rounds``. On an idle 2-core machine
    ~2; the machine is shared, and a ratio of 2 workers is bounded by this."""
    from concurrent.futures import ProcessPoolExecutor
    best = 0.0
    with ProcessPoolExecutor(2) as pool:
        list(pool.map(spin, [1000, 1000]))  # both started
        for _ in range(rounds):
            start = time.perf_counter()
            pool.submit(spin).result()
            one = time.perf_counter() - start
            start = time.perf_counter()
            list(pool.map(spin, [3_000_000, 3_000_000]))
            best = max(best, 2 * one / (time.perf_counter() - start))
    return best


def measure(args, client=None, address=None):
    """One braking.study: wall [s], CPU [s] of this process and of the workers
    (client given), the client's peak memory [MB] and the table's figures."""
    from bikemodels import braking
    workers_cpu = sum(client.run(cpu_seconds).values()) if client else 0.0
    with PeakMemory() as memory:
        start, cpu = time.perf_counter(), cpu_seconds()
        res = braking.study(*args, scheduler=address)
        wall, client_cpu = time.perf_counter() - start, cpu_seconds() - cpu
    out = {"wall": wall, "client_cpu": client_cpu, "peak_mb": memory.peak,
           "growth_mb": memory.peak - memory.start,
           "runs": len(res.frame), "failed": int((res.frame["error"] != "").sum()),
           "redraws": res.redraws, "outcomes": res.frame["outcome"].value_counts().to_dict(),
           "sum_run_wall": float(res.frame["wall_time"].sum())}
    if client:
        out["workers_cpu"] = sum(client.run(cpu_seconds).values()) - workers_cpu
    return out


def case(name, riders):
    """One case in this (fresh) process, as JSON: the cluster's start, the
    first (cold) study on it, then in-process and warm 2-worker studies."""
    from dask.distributed import Client

    from bikemodels.dask_runner import local_cluster

    if name == "matrix":
        args, rounds = ("all", "all", SPEEDS, PRESSURE), ROUNDS
    else:
        args, rounds = (f"sample:{riders}:1", "good", [20], PRESSURE), 1
    warm_up()
    out = {"in-process": [], "2 workers": []}
    start = time.perf_counter()
    with local_cluster(2) as cluster, Client(cluster) as client:
        out["cluster_start"] = time.perf_counter() - start
        address = cluster.scheduler_address
        if name == "matrix":
            out["cold"] = measure(args, client, address)
        client.run(warm_up)
        for _ in range(rounds):
            out["in-process"].append(measure(args))
            out["2 workers"].append(measure(args, client, address))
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


def _report(label, r):
    cpu = r["workers_cpu"] if "workers_cpu" in r else r["client_cpu"]
    where = (f" in the workers, + {r['client_cpu']:.2f} s in the client and its scheduler"
             if "workers_cpu" in r else "")
    print(f"  {label:18s} {r['runs']} runs in {r['wall']:6.2f} s, {r['wall'] / r['runs'] * 1e3:5.1f}"
          f" ms a run; CPU {cpu / r['runs'] * 1e3:5.1f} ms a run{where}; client peak memory "
          f"{r['peak_mb']:.0f} MB (+{r['growth_mb']:.0f} MB in the study); {r['failed']} failed")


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

    capacity = parallel_capacity()
    print(f"two processes of pure CPU work now get {capacity:.2f}x the throughput of one "
          f"(the bound of any 2-worker ratio below)")
    single = single_run()
    print(f"\n(a) the paper's matrix: 7 riders x 4 grips x 4 speeds, {PRESSURE}; "
          f"best of {ROUNDS}, interleaved")
    matrix = _in_subprocess("matrix", 0)
    inproc, dask = (min(matrix[side], key=lambda r: r["wall"])
                    for side in ("in-process", "2 workers"))
    cold = matrix["cold"]
    _report("in-process", inproc)
    _report("2 workers warm", dask)
    _report("2 workers cold", cold)
    print(f"  {'':18s} (the first study on a cluster just started, + "
          f"{matrix['cluster_start']:.1f} s starting it: a `--workers 2` command pays "
          f"{matrix['cluster_start'] + cold['wall']:.1f} s)")
    print(f"  2 workers against in-process: {inproc['wall'] / dask['wall']:.2f}x warm, "
          f"{inproc['wall'] / (cold['wall'] + matrix['cluster_start']):.2f}x with the "
          f"cluster's start and the cold study")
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
    mc = _in_subprocess("mc", args.riders)
    inproc, dask = mc["in-process"][0], mc["2 workers"][0]
    _report("in-process", inproc)
    _report("2 workers warm", dask)
    print(f"  {'':18s} (+ {mc['cluster_start']:.1f} s starting the cluster)")
    print(f"  2 workers against in-process: {inproc['wall'] / dask['wall']:.2f}x "
          f"(target >= 1.8x on 2 cores; load average now {os.getloadavg()[0]:.1f}; "
          f"two processes of CPU work get {parallel_capacity():.2f}x one now)")
    print(f"  {inproc['redraws']} riders drawn again (could not sit on the bike); "
          f"outcomes: {inproc['outcomes']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
