"""The benchmarks are the package ``bench``, run from the checkout root
(``python -m bench.<script>``): ``codegen`` imports from the checkout there,
and the src layout keeps the uncompiled bikemodels off that path, so they
measure the installed, compiled package, as the tests do. No bench module
edits the import path or loads codegen by file path, and the shared modules
do nothing when imported. Only cheap checks here; the timings themselves are
`make bench`'s."""
import re
import subprocess
import sys
from pathlib import Path

from tests.paths import ROOT

BENCH = ROOT / "bench"
PATH_EDIT = re.compile(r"sys\.path\.(insert|append)|PYTHONPATH=|spec_from_file_location\(\s*\"codegen")
SCRIPTS = sorted(p.stem for p in BENCH.glob("bench_*.py")) + ["run_all"]
SHARED = sorted(p.stem for p in BENCH.glob("*.py") if p.stem not in SCRIPTS + ["__init__"])


def test_no_bench_module_edits_the_import_path():
    modules = sorted(BENCH.glob("*.py"))
    assert len(modules) >= 10  # __init__, run_all, the shared modules and the bench_*.py
    offenders = [f"{path.name}:{n}" for path in modules
                 for n, line in enumerate(path.read_text().splitlines(), start=1)
                 if PATH_EDIT.search(line) and not line.lstrip().startswith("#")]
    assert not offenders, f"bench modules edit the import path: {offenders}"


def test_a_bench_script_runs_against_the_installed_package_from_the_root(subprocess_env):
    proc = subprocess.run([sys.executable, "-m", "bench.bench_eigen", "--speeds", "50",
                           "--repeat", "1"], cwd=ROOT, env=subprocess_env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    difference = float(re.search(r"ours vs numpy eigvals: (\S+)", proc.stdout).group(1))
    assert difference < 1e-10  # the closed-form quartic agrees with LAPACK (measured ~1e-14)


def test_shared_modules_import_without_side_effects_and_codegen_is_the_checkouts(subprocess_env):
    # importing every shared module loads neither the package nor codegen
    # (nothing to exit on); the symbolic baselines' codegen is the checkout's
    code = ("import sys\n"
            + "".join(f"import bench.{name}\n" for name in SHARED)
            + "print('bikemodels' in sys.modules, 'codegen' in sys.modules)\n"
            "import codegen; print(codegen.__file__)\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=subprocess_env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    loaded, codegen_file = proc.stdout.splitlines()
    assert loaded == "False False"
    assert Path(codegen_file).parent == ROOT / "codegen"


def test_every_bench_script_imports_without_running(subprocess_env):
    code = "".join(f"import bench.{name}\n" for name in SCRIPTS)
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=subprocess_env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout == ""  # a script's work is in its main()
