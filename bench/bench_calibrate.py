"""Calibration: a 4-parameter fit to a 2 s braking run, the old serial fit
against the new one side by side: wall time and simulations.

A synthetic measurement (the test rider on the test bike, good grip, from
25 km/h, 300 bar/s to 30 bar held, 2 s of braking at 200 Hz) of known
parameters with seeded noise on vehicle speed, front wheel speed, pitch
rate and fork travel; braking.calibrate fits mu_pad, c_fork, k_fork and
k_arm (the shipped values start the fit, the start speed given).

braking.calibrate takes its Jacobian by finite differences (scipy
least_squares, 2-point, one simulation per parameter and iteration): no
sensitivities. Three ways of running the same fit, in one process:

- baseline: the fit as it was, serial, a model built for every trial (its
  static equilibrium solved again for each);
- reuse: serial (workers=1), one model given each trial's parameters in
  place, the static equilibrium solved again only for a trial whose change
  moves it (k_fork, k_arm; not mu_pad, c_fork);
- threads: reuse, and the Jacobian's simulations on ``workers`` threads
  (default: every core, at most one per parameter).

Each is run twice, in the order baseline, reuse, threads, threads, reuse,
baseline (the machine's load drifts), the faster run kept. All three give
the same estimates (printed: the largest relative difference). The cores
are shared: the load average before and after is printed; the threads'
gain is bounded by the serial part of each iteration (its one simulation
at the trial point: 5/3 at most for 4 parameters on 2 cores) and by what
else runs on the cores ("cores used": the process's CPU time over the
wall time). "equilibria": the static equilibria solved (a Newton solve of
about 10 ms each, against about 0.1 s for the run).

    .venv/bin/python -m bench.bench_calibrate
"""
from __future__ import annotations

import contextlib
import os
import time
from unittest import mock

import numpy as np

from bench.installed import require_installed_package

from bikemodels import braking
from bikemodels.braking import calibration
from bikemodels.braking.measurement import Measurement

KMH, BAR = 1 / 3.6, 1e5
SPEED = 25 * KMH
TRUE = {"mu_pad": 0.40, "c_fork": 3000.0, "k_fork": 30000.0, "k_arm": 6000.0}
NOISE = {"vehicle_speed": 0.05, "front_wheel_speed": 0.05, "pitch_rate": 0.02,
         "fork_deflection": 5e-4}
RATE = 200.0  # Hz
DURATION = 2.0  # s


def measurement(shipped):
    t = np.arange(int(DURATION * RATE) + 1) / RATE
    series = braking.PressureSeries(t, np.minimum(t * 300 * BAR, 30 * BAR))
    model = braking.BrakingModel(shipped.with_values(**TRUE))
    result = braking.run(model, braking.Manoeuvre(SPEED, series, sample_rate=RATE, rtol=1e-7,
                                                  atol=1e-9, stop_at_nose_over=False,
                                                  free_roll=1 / RATE))
    at = result.signals["time"].to_numpy()
    rng = np.random.default_rng(4)
    signals = {n: np.interp(t, at, result.signals[n].to_numpy()) + rng.normal(0, s, t.size)
               for n, s in NOISE.items()}
    return Measurement(t, series, signals)


def _model_per_trial(problem, params):
    """The fit as it was: a new model (and static equilibrium) every trial."""
    return braking.BrakingModel(params, road=problem.road)


def fit(shipped, m, mode):
    """(wall time [s], the process's CPU time over it [s], static equilibria
    solved, Calibration) of one fit."""
    solves = []
    solve = braking.BrakingModel._solve_static

    def counted(model, *args, **kwargs):
        solves.append(1)
        return solve(model, *args, **kwargs)

    with mock.patch.object(calibration._Problem, "_model", _model_per_trial) \
            if mode == "baseline" else contextlib.nullcontext(), \
            mock.patch.object(braking.BrakingModel, "_solve_static", counted):
        start, cpu = time.perf_counter(), time.process_time()
        cal = braking.calibrate(shipped, m, list(TRUE), speed=SPEED,
                                workers=None if mode == "threads" else 1)
        return time.perf_counter() - start, time.process_time() - cpu, len(solves), cal


def main():
    require_installed_package()
    modes = ("baseline", "reuse", "threads")
    workers = calibration._workers(None, len(TRUE))
    print("=" * 78)
    print(f"bench_calibrate: 4-parameter fit ({', '.join(TRUE)}) to a {DURATION:g} s run")
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"machine: {os.cpu_count()} CPUs ({calibration.available_cores()} available), load "
          f"average {load}; Jacobian: finite differences (scipy least_squares 2-point); "
          f"threads: {workers} workers")
    shipped = braking.assemble("test_rider", grip="good")
    m = measurement(shipped)
    fit(shipped, m, "reuse")  # warm-up (imports, first-call costs)
    best = {}
    for mode in modes + modes[::-1]:
        wall, cpu, solves, cal = fit(shipped, m, mode)
        if mode not in best or wall < best[mode][0]:
            best[mode] = (wall, cpu, solves, cal)
    print(f"measurement: {m.time.size} samples x {len(m.signals)} signals")
    base_wall, _, _, base = best["baseline"]
    # cores used: the process's CPU time over the wall time (what the
    # machine's other load left the fit)
    print(f"{'fit':<9} {'wall [s]':>9} {'sims':>5} {'s/sim':>7} {'speed-up':>9} "
          f"{'cores used':>11} {'equilibria':>11}")
    for mode in modes:
        wall, cpu, solves, cal = best[mode]
        print(f"{mode:<9} {wall:>9.2f} {cal.simulations:>5d} {wall / cal.simulations:>7.3f} "
              f"{base_wall / wall:>8.2f}x {cpu / wall:>11.2f} {solves:>11d}")
    differs = max(abs(cal.estimates[n] / base.estimates[n] - 1)
                  for *_, cal in best.values() for n in TRUE)
    print(f"estimates: largest relative difference from the baseline's {differs:.1e}")
    cal = best["threads"][-1]
    print(f"{'parameter':<10} {'true':>10} {'start':>10} {'estimate':>12} {'std err':>10}")
    for name, value in TRUE.items():
        print(f"{name:<10} {value:>10g} {shipped.values[name]:>10g} "
              f"{cal.estimates[name]:>12.6g} {cal.standard_errors[name]:>10.3g}")
    within = all(abs(cal.estimates[n] - v) < 3 * cal.standard_errors[n] for n, v in TRUE.items())
    print(f"all within 3 standard errors of the truth: {within}; reduced chi-square "
          f"{cal.reduced_chi_square:.3f}; unidentifiable: {cal.unidentifiable or 'none'}")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
