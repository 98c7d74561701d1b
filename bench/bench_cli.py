"""Benchmark: how long the ``bikemodels`` command takes to start.

Run standalone from the checkout: ``.venv/bin/python bench/bench_cli.py``
or ``.venv/bin/python -m bench.bench_cli`` (``--repeat N``, default 15).

Times, each in a fresh subprocess, ``bikemodels --version`` and
``bikemodels stability --help`` (options listed, nothing computed: the
parser imports no model) beside ``python -c pass``, the interpreter's own
start, and prints the median of N runs of each and its excess over that
baseline. ``bikemodels`` is the installed script next to this Python, else
``python -m bikemodels``.
"""
from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import time

REPEAT = 15


def _bikemodels():
    """The command line that starts ``bikemodels``."""
    script = shutil.which("bikemodels", path=os.path.dirname(sys.executable))
    return [script] if script else [sys.executable, "-m", "bikemodels"]


def _median_seconds(argv, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=REPEAT, help=f"runs of each (default {REPEAT})")
    args = parser.parse_args(argv)

    bikemodels = _bikemodels()
    print(f"bikemodels start-up: {' '.join(bikemodels)}; median of {args.repeat} runs")
    print(f"{'command':<30} {'median [ms]':>12} {'over python -c pass [ms]':>25}")
    baseline = _median_seconds([sys.executable, "-c", "pass"], args.repeat)
    print(f"{'python -c pass':<30} {baseline * 1e3:>12.1f}")
    for options in (["--version"], ["stability", "--help"]):
        seconds = _median_seconds([*bikemodels, *options], args.repeat)
        label = " ".join(["bikemodels", *options])
        print(f"{label:<30} {seconds * 1e3:>12.1f} {(seconds - baseline) * 1e3:>25.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
