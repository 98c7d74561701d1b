"""A recovery map: 51 speeds x 3 rear crown radii, roll-rate kicks, four ways.

The benchmark bicycle at 0-10 m/s (0.2 m/s steps), rear crowns 0, 0.1 and
0.3 m, roll-rate kicks up to 4 rad/s, the default 40 s horizon and
thresholds (bikemodels.whipple.recovery_map): ~8000 nonlinear simulations.

1. in-process on 2 threads (the default: the compiled integrator releases
   the GIL) and on 1 thread;
2. on a local Dask cluster of 2 single-threaded workers (cluster start
   included), checked equal to the in-process map;
3. scipy's solve_ivp (RK45, the same Dormand-Prince 5(4) pair) on our native
   right-hand side, one thread (a Python loop per step holds the GIL). The
   full scipy map would take ~10 minutes here, so a subset of speeds (every
   ``--subset``-th) is run by both integrators on one thread and the scipy
   time of the whole map extrapolated from the per-simulation ratio.

    .venv/bin/python -m bench.bench_recovery [--speeds 51] [--subset 10]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from bench.installed import require_installed_package
from bench.machine import banner
from bench.tables import ratio, table

CROWNS = [0.0, 0.1, 0.3]
MAX_KICK = 4.0  # rad/s: above the knife-edge benchmark's basin (2.7 rad/s); crowned, it recovers from all above 8 m/s


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=int, default=51, help="speeds from 0 to 10 m/s")
    parser.add_argument("--subset", type=int, default=10,
                        help="every N-th speed for the scipy comparison")
    args = parser.parse_args(argv)
    require_installed_package()
    from bikemodels.whipple import recovery

    wall = time.perf_counter()
    banner(f"bench_recovery: {args.speeds} speeds x {len(CROWNS)} rear crowns, roll-rate kicks "
           f"up to {MAX_KICK:g} rad/s")
    speeds = np.linspace(0.0, 10.0, args.speeds)

    def run(label, **kw):
        start = time.perf_counter()
        result = recovery("roll-rate", kw.pop("speeds", speeds), rear_crowns=CROWNS,
                          max_kick=MAX_KICK, **kw)
        return label, result, time.perf_counter() - start

    runs = [run("in-process, 2 threads", threads=2), run("in-process, 1 thread", threads=1),
            run("local Dask cluster, 2 workers", workers=2)]
    reference = runs[0][1]
    same = all(r.frame.equals(reference.frame) for _, r, _ in runs[1:])
    rows = [[label, f"{sec:.1f}", r.simulations, f"{r.simulations / sec:.0f}",
             ratio(sec, runs[0][2])] for label, r, sec in runs]

    subset = speeds[::args.subset]
    _, native_sub, t_native = run("native subset", speeds=subset, threads=1)
    _, scipy_sub, t_scipy = run("scipy subset", speeds=subset, threads=1, method="RK45")
    per_native = t_native / native_sub.simulations
    per_scipy = t_scipy / scipy_sub.simulations
    t_full = runs[1][2] * per_scipy / per_native  # the 1-thread map, scaled per simulation
    rows.append(["scipy RK45 on the native RHS, 1 thread (extrapolated)", f"{t_full:.0f}",
                 reference.simulations, f"{reference.simulations / t_full:.0f}",
                 ratio(t_full, runs[0][2])])
    table("the whole map (wall time; simulations per second)",
          ["how", "s", "simulations", "sim/s", "vs 2 threads"], rows,
          f"maps equal (in-process 1 and 2 threads, Dask): {same}")
    diff = np.abs(native_sub.frame.recovered.to_numpy() - scipy_sub.frame.recovered.to_numpy())
    table(f"the subset, {subset.size} speeds x {len(CROWNS)} crowns, one thread each",
          ["integrator", "s", "simulations", "ms per simulation", "vs compiled"],
          [["compiled Dormand-Prince 5(4)", f"{t_native:.1f}", native_sub.simulations,
            f"{per_native * 1e3:.1f}", "1.00x"],
           ["scipy solve_ivp RK45, native RHS", f"{t_scipy:.1f}", scipy_sub.simulations,
            f"{per_scipy * 1e3:.1f}", ratio(per_scipy, per_native)]],
          f"largest difference of the recovered kicks: {diff.max():.3g} rad/s "
          f"(bisection tolerance {native_sub.tolerance:g} rad/s)")
    print(f"\nbench_recovery done in {time.perf_counter() - wall:.0f} s")


if __name__ == "__main__":
    main()
