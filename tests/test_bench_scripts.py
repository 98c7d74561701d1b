"""The benchmarks measure the installed, compiled package, as the tests do:
no bench script puts the checkout on sys.path (that made `make bench` import
the uncompiled bikemodels/_native and stop). Only cheap checks here; the
timings themselves are `make bench`'s."""
import re
import subprocess
import sys
from pathlib import Path
from tests.paths import ROOT

BENCH = ROOT / "bench"
PATH_EDIT = re.compile(r"sys\.path\.(insert|append)|PYTHONPATH=")


def test_no_bench_script_puts_the_checkout_on_sys_path():
    scripts = sorted(BENCH.glob("*.py"))
    assert len(scripts) >= 6  # run_all, common and the bench_*.py
    offenders = [f"{path.name}:{n}" for path in scripts
                 for n, line in enumerate(path.read_text().splitlines(), start=1)
                 if PATH_EDIT.search(line) and not line.lstrip().startswith("#")]
    assert not offenders, f"bench scripts edit the import path: {offenders}"


def test_a_bench_script_runs_against_the_installed_package(tmp_path):
    proc = subprocess.run([sys.executable, str(BENCH / "bench_eigen.py"), "--speeds", "50",
                           "--repeat", "1"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    difference = float(re.search(r"ours vs numpy eigvals: (\S+)", proc.stdout).group(1))
    assert difference < 1e-10  # the closed-form quartic agrees with LAPACK (measured ~1e-14)


def test_codegen_is_importable_from_common_without_the_checkout_on_sys_path(tmp_path):
    code = ("import sys; sys.path.insert(0, %r); import common, codegen, bikemodels; "
            "print(codegen.__file__); print(bikemodels.__file__)" % str(BENCH))
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    codegen_file, bikemodels_file = proc.stdout.split()
    assert Path(codegen_file).parent == ROOT / "codegen"
    assert Path(bikemodels_file).parent != ROOT / "bikemodels"  # the installed copy
