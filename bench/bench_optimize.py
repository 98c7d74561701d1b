"""Optimisation and sweeps: the two-crown problem cold, and a 100 x 100 x 200 sweep three ways.

1. ``optimize('min-weave-speed', rcR 0-0.3, rcF 0-0.2, capsize_speed>=6)``
   from a cold start (a fresh process: casadi graph construction, coarse
   grid, 4 IPOPT starts): wall time and IPOPT iterations.
2. The sweep of 100 x 100 crown radii x 200 speeds (0-10 m/s): in-process,
   on a two-worker local Dask cluster (startup included), and the same table
   from a per-point numpy loop (``Whipple.linear_matrices``, numpy
   ``eigvals`` of the state matrices at the 200 speeds, critical speeds by
   sign changes on the grid, linearly interpolated), side by side.

    .venv/bin/python -m bench.bench_optimize [--n 100]   (after make install)
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time

import numpy as np

from bench.installed import require_installed_package

COLD = """
import time, json
t = time.perf_counter()
from bikemodels.whipple.optimize import optimize
r = optimize("min-weave-speed", {"rcR": (0, 0.3), "rcF": (0, 0.2)}, ["capsize_speed>=6"])
print(json.dumps({"seconds": time.perf_counter() - t, "status": r.status,
                  "iterations": [s.iterations for s in r.starts],
                  "ipopt_seconds": sum(s.seconds for s in r.starts),
                  "optimum": r.optimum, "weave": r.weave_speed}))
"""


def numpy_loop(axes, speeds):
    from bikemodels.whipple import Whipple, WhippleParameters

    base = WhippleParameters.benchmark()
    rows = []
    for rcR in axes["rcR"]:
        for rcF in axes["rcF"]:
            m = Whipple(base.with_crowns(rcR, rcF)).linear_matrices()
            Mi = np.linalg.inv(m.M)
            A = np.zeros((len(speeds), 4, 4))
            A[:, 0, 2] = A[:, 1, 3] = 1.0
            A[:, 2:, :2] = -(Mi @ (m.g * m.K0 + speeds[:, None, None] ** 2 * m.K2))
            A[:, 2:, 2:] = -speeds[:, None, None] * (Mi @ m.C1)
            real = np.linalg.eigvals(A).real.max(axis=1)
            stable = real < 0
            edges = np.flatnonzero(np.diff(stable.astype(int)) != 0)
            cross = [speeds[i] - real[i] * (speeds[i + 1] - speeds[i]) / (real[i + 1] - real[i])
                     for i in edges]
            rows.append((rcR, rcF, cross[0] if cross else np.nan, real.max()))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100, help="grid points per crown radius")
    args = ap.parse_args(argv)
    require_installed_package()
    # away from the checkout, so the fresh process imports the installed package
    out = subprocess.run([sys.executable, "-c", COLD], capture_output=True, text=True,
                         check=True, cwd=tempfile.gettempdir())
    cold = json.loads(out.stdout.strip().splitlines()[-1])
    print("two-crown problem (min weave speed, capsize >= 6 m/s), cold start in a fresh process:")
    print(f"  wall {cold['seconds']:.2f} s (IPOPT itself {cold['ipopt_seconds']:.3f} s), "
          f"IPOPT iterations per start {cold['iterations']}, status {cold['status']}, "
          f"optimum {cold['optimum']}, weave speed {cold['weave']:.6f} m/s")

    from bikemodels.whipple.sweep import sweep

    axes = {"rcR": np.linspace(0, 0.3, args.n), "rcF": np.linspace(0, 0.2, args.n)}
    speeds = np.linspace(0.0, 10.0, 200)
    n = args.n * args.n
    t = time.perf_counter()
    local = sweep(axes, speeds)
    t_in = time.perf_counter() - t
    t = time.perf_counter()
    dask = sweep(axes, speeds, workers=2)
    t_dask = time.perf_counter() - t
    same = local.frame.equals(dask.frame)
    t = time.perf_counter()
    rows = numpy_loop(axes, speeds)
    t_np = time.perf_counter() - t
    first = np.array([r[2] for r in rows])
    lows = local.frame["stable_low"].to_numpy(dtype=float)
    both = np.isfinite(first) & np.isfinite(lows)
    agree = np.nanmax(np.abs(first[both] - lows[both])) if both.any() else float("nan")
    print(f"\nsweep {args.n} x {args.n} crown radii x {len(speeds)} speeds ({n} points):")
    print(f"  {'route':<34} {'wall [s]':>9} {'per point':>11} {'numpy loop / this':>18}")
    for name, sec in (("in-process (bikemodels sweep)", t_in),
                      ("2-worker local Dask cluster", t_dask),
                      ("per-point numpy loop", t_np)):
        print(f"  {name:<34} {sec:9.2f} {1e3 * sec / n:8.3f} ms {t_np / sec:17.1f}x")
    print(f"  Dask table identical to in-process: {same}; numpy loop's first stable speed "
          f"(grid-interpolated) vs exact: max difference {agree:.2e} m/s")


if __name__ == "__main__":
    main()
