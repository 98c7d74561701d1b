"""Timing on a shared, noisy machine: calls calibrated to a target duration,
the best of interleaved rounds (every case run in turn in each round)."""
from __future__ import annotations

import time
import timeit


def calibrate(fn, target=0.05):
    """How many calls take about ``target`` seconds (at least 1; 1 untried if target <= 0)."""
    if target <= 0:
        return 1
    start = time.perf_counter()
    fn()
    one = max(time.perf_counter() - start, 1e-7)
    number = max(1, int(target / one))
    if number > 1:  # refine with a short loop
        k = min(number, 50)
        start = time.perf_counter()
        for _ in range(k):
            fn()
        one = max((time.perf_counter() - start) / k, 1e-9)
        number = max(1, int(target / one))
    return number


def interleaved_best(cases: dict, repeat=5, target=0.05):
    """Best seconds per call of each case, the cases run in turn in each round."""
    numbers = {name: calibrate(fn, target) for name, fn in cases.items()}
    best = {name: float("inf") for name in cases}
    for _ in range(repeat):
        for name, fn in cases.items():
            t = timeit.Timer(fn).timeit(numbers[name]) / numbers[name]
            best[name] = min(best[name], t)
    return best


def timed_rounds(cases: dict, rounds=3, slow=(), slow_rounds=1):
    """For slow batch runs: (best seconds, first output) per case. The first
    (checking) run is timed too; then ``rounds`` interleaved rounds, or only
    ``slow_rounds`` for the cases named in ``slow``."""
    best, first = {}, {}
    for name, fn in cases.items():
        start = time.perf_counter()
        first[name] = fn()
        best[name] = time.perf_counter() - start
    for k in range(rounds):
        for name, fn in cases.items():
            if name in slow and k >= slow_rounds:
                continue
            start = time.perf_counter()
            fn()
            best[name] = min(best[name], time.perf_counter() - start)
    return best, first
