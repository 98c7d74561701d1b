"""Run every bench/bench_*.py in turn, each in its own subprocess, and print their output.

From the checkout root (each script runs as ``python -m bench.<name>`` there):

    .venv/bin/python -m bench.run_all            # all of them
    .venv/bin/python -m bench.run_all rhs linear # names containing these words

A failing script does not stop the others; the exit status is non-zero if
any failed. Each script gets ``--timeout`` seconds (default 900). A run of
all of them writes what they printed to docs/_generated/benchmarks.md, the
documentation's current results (bench/report.py).
"""
from __future__ import annotations

import argparse
import datetime
import os
import subprocess
import sys
import threading
import time

from bench.paths import ROOT
from bench.report import PAGE, ScriptRun, write_page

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
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    summary = []
    for script in scripts:
        print(f"\n{'#' * 78}\n# {script.relative_to(ROOT)}\n{'#' * 78}", flush=True)
        start = time.perf_counter()
        status, output = _run(script, env, args.timeout)
        result = ("ok" if status == 0 else f"TIMED OUT after {args.timeout:.0f} s" if status is None
                  else f"FAILED (exit {status})")
        summary.append(ScriptRun(script.name, result, time.perf_counter() - start, output))
        if status != 0:
            print(f"\nrun_all: {script.name} {result}", flush=True)

    print(f"\n{'#' * 78}\n# run_all summary\n{'#' * 78}")
    width = max(len(r.name) for r in summary)
    for r in summary:
        print(f"{r.name.ljust(width)}  {r.seconds:7.1f} s  {r.result}")
    failed = [r.name for r in summary if r.result != "ok"]
    print(f"{len(summary) - len(failed)} of {len(summary)} scripts succeeded")
    if args.only:
        print(f"run_all: a partial run, {PAGE.relative_to(ROOT)} left as it was")
    else:
        from bench.machine import machine_report
        print(f"run_all: wrote {write_page(summary, machine_report(), when).relative_to(ROOT)}")
    return 1 if failed else 0


def _run(script, env, timeout):
    """Run one script, its output printed as it comes and kept: (exit status,
    or None if it timed out; what it printed)."""
    proc = subprocess.Popen([sys.executable, "-m", f"bench.{script.stem}"], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, text=True, errors="replace")
    lines = []

    def tee():
        for line in proc.stdout:
            print(line, end="", flush=True)
            lines.append(line)

    reader = threading.Thread(target=tee, daemon=True)
    reader.start()
    try:
        status = proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        status = None
    reader.join()
    return status, "".join(lines)


if __name__ == "__main__":
    sys.exit(main())
