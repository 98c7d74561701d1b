"""The machine a benchmark ran on: CPU, load, compiler flags and library
versions, printed above its tables (the machine is shared and noisy)."""
from __future__ import annotations

import os
import platform
import re
import subprocess
import sysconfig
from pathlib import Path

from bench.paths import ROOT


def _cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _nproc():
    try:
        return subprocess.run(["nproc"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return str(os.cpu_count())


def native_compile_args():
    """COMPILE_ARGS of setup.py (the flags the native extension is built with)."""
    text = (ROOT / "setup.py").read_text()
    match = re.search(r"COMPILE_ARGS\s*=\s*\[([^\]]*)\]", text)
    if not match:
        return None
    return re.findall(r"[\"']([^\"']+)[\"']", match.group(1))


def machine_report():
    import numpy
    import scipy
    versions = [f"python {platform.python_version()}", f"numpy {numpy.__version__}",
                f"scipy {scipy.__version__}"]
    for mod in ("sympy", "symengine", "casadi", "pydy", "Cython"):
        try:
            versions.append(f"{mod} {__import__(mod).__version__}")
        except ImportError:
            versions.append(f"{mod} absent")
    args = native_compile_args()
    o3 = "unknown (COMPILE_ARGS not found in setup.py)" if args is None else (
        ("yes" if "-O3" in args else "NO") + f" (setup.py COMPILE_ARGS = {' '.join(args)})")
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    lines = [
        f"machine: nproc = {_nproc()}, CPU = {_cpu_model()}, load average {load}",
        f"native extension built with -O3: {o3}",
        f"Python's default extension CFLAGS (used by PyDy's build): "
        f"{sysconfig.get_config_var('CFLAGS')}",
        "versions: " + ", ".join(versions),
    ]
    return "\n".join(lines)


def banner(title):
    print("=" * 78)
    print(title)
    print(machine_report())
    print("=" * 78, flush=True)
