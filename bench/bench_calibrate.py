"""Calibration: a 4-parameter fit to a 2 s braking run, wall time and simulations.

A synthetic measurement (the test rider on the test bike, good grip, from
25 km/h, 300 bar/s to 30 bar held, 2 s of braking at 200 Hz) of known
parameters with seeded noise on vehicle speed, front wheel speed, pitch
rate and fork travel; braking.calibrate fits mu_pad, c_fork, k_fork and
k_arm (the shipped values start the fit, the start speed given).

braking.calibrate takes its Jacobian by finite differences (scipy
least_squares, 2-point, one simulation per parameter and iteration): no
sensitivities, so the baseline run side by side is one simulation of the
same run, and the fit's cost is reported in simulations of it. The fit is
serial (one core of the machine's); the load average is printed.

    .venv/bin/python -m bench.bench_calibrate
"""
from __future__ import annotations

import os
import time

import numpy as np

from bench.installed import require_installed_package

from bikemodels import braking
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
    start = time.perf_counter()
    result = braking.run(model, braking.Manoeuvre(SPEED, series, sample_rate=RATE, rtol=1e-7,
                                                  atol=1e-9, stop_at_nose_over=False))
    one_run = time.perf_counter() - start
    at = result.signals["time"].to_numpy()
    rng = np.random.default_rng(4)
    signals = {n: np.interp(t, at, result.signals[n].to_numpy()) + rng.normal(0, s, t.size)
               for n, s in NOISE.items()}
    return Measurement(t, series, signals), one_run


def one_simulation(shipped, m):
    """The baseline: one run as the fit makes it (the shipped values)."""
    model = braking.BrakingModel(shipped)
    start = time.perf_counter()
    braking.run(model, braking.Manoeuvre(SPEED, m.pressure, free_roll=0.2, sample_rate=RATE,
                                         rtol=1e-7, atol=1e-9, stop_at_nose_over=False))
    return time.perf_counter() - start


def main():
    require_installed_package()
    print("=" * 78)
    print(f"bench_calibrate: 4-parameter fit ({', '.join(TRUE)}) to a {DURATION:g} s run")
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"machine: {os.cpu_count()} CPUs, load average {load}; Jacobian: finite "
          "differences (scipy least_squares 2-point), the fit serial")
    shipped = braking.assemble("test_rider", grip="good")
    m, truth_run = measurement(shipped)
    baseline = min(one_simulation(shipped, m) for _ in range(3))
    start = time.perf_counter()
    cal = braking.calibrate(shipped, m, list(TRUE), speed=SPEED)
    wall = time.perf_counter() - start
    print(f"measurement: {m.time.size} samples x {len(m.signals)} signals "
          f"(its run {truth_run:.2f} s)")
    print(f"one simulation (baseline, best of 3): {baseline:.3f} s")
    print(f"fit: {wall:.1f} s wall, {cal.simulations} simulations "
          f"({wall / cal.simulations:.3f} s each, {wall / baseline / cal.simulations:.2f} x "
          f"the baseline run), {wall / baseline:.0f} baseline runs in all")
    print(f"{'parameter':<10} {'true':>10} {'start':>10} {'estimate':>12} {'std err':>10}")
    for name, value in TRUE.items():
        print(f"{name:<10} {value:>10g} {shipped.values[name]:>10g} "
              f"{cal.estimates[name]:>12.6g} {cal.standard_errors[name]:>10.3g}")
    within = all(abs(cal.estimates[n] - v) < 3 * cal.standard_errors[n] for n, v in TRUE.items())
    print(f"all within 3 standard errors of the truth: {within}; reduced chi-square "
          f"{cal.reduced_chi_square:.3f}; unidentifiable: {cal.unidentifiable or 'none'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
