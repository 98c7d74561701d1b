"""Run every bench/bench_*.py in turn, each in its own subprocess, and print their output.

From the checkout root (each script runs as ``python -m bench.<name>`` there):

    .venv/bin/python -m bench.run_all            # all of them
    .venv/bin/python -m bench.run_all rhs linear # names containing these words

A failing script does not stop the others; the exit status is non-zero if
any failed. Each script gets ``--timeout`` seconds (default 900).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

from bench.paths import ROOT

BENCH = ROOT / "bench"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("only", nargs="*", help="run only scripts whose name contains one of these")
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds per script")
    args = parser.parse_args(argv)

    scripts = sorted(BENCH.glob("bench_*.py"))
    if args.only:
        scripts = [s for s in scripts if any(word in s.stem for word in args.only)]
    if not scripts:
        print("run_all: no benchmark scripts matched")
        return 1
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    summary = []
    for script in scripts:
        print(f"\n{'#' * 78}\n# {script.relative_to(ROOT)}\n{'#' * 78}", flush=True)
        start = time.perf_counter()
        try:
            status = subprocess.run([sys.executable, "-m", f"bench.{script.stem}"], cwd=ROOT,
                                    env=env, timeout=args.timeout).returncode
            result = "ok" if status == 0 else f"FAILED (exit {status})"
        except subprocess.TimeoutExpired:
            status, result = -1, f"TIMED OUT after {args.timeout:.0f} s"
        summary.append((script.name, result, time.perf_counter() - start))
        if status != 0:
            print(f"\nrun_all: {script.name} {result}", flush=True)

    print(f"\n{'#' * 78}\n# run_all summary\n{'#' * 78}")
    width = max(len(name) for name, _, _ in summary)
    for name, result, seconds in summary:
        print(f"{name.ljust(width)}  {seconds:7.1f} s  {result}")
    failed = [name for name, result, _ in summary if result != "ok"]
    print(f"{len(summary) - len(failed)} of {len(summary)} scripts succeeded")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
