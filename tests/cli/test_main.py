"""`bikemodels` itself: --version, --help, the entry points, and a start that
loads no model (the parser imports light modules only)."""
import subprocess
import sys

import pytest

from tests.paths import ROOT

COMMANDS = ["stability", "optimize", "sweep", "tyre", "brake", "calibrate", "brake-study"]
# what `--version` and `COMMAND --help` must not import: the models are for
# running a command, not for listing its options
HEAVY = {"scipy", "pandas", "matplotlib", "casadi", "dask", "distributed", "sympy"}
COMPILED = ("bikemodels._native.", "bikemodels._generated")


def python_m_bikemodels(cwd, env, *argv, python_options=()):
    return subprocess.run([sys.executable, *python_options, "-m", "bikemodels", *argv],
                          capture_output=True, text=True, cwd=cwd, env=env, timeout=120)


def test_version_and_python_m(tmp_path, subprocess_env):
    import tomllib

    import bikemodels

    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"].get("version")
    proc = python_m_bikemodels(tmp_path, subprocess_env, "--version")
    assert proc.returncode == 0 and proc.stdout.strip() == f"bikemodels {bikemodels.__version__}"
    if version is not None:  # the installed package is the checkout's
        assert bikemodels.__version__ == version


@pytest.mark.parametrize("argv", [["--version"]] + [[command, "--help"] for command in COMMANDS],
                         ids=" ".join)
def test_listing_options_imports_no_model(tmp_path, subprocess_env, argv):
    # a fresh interpreter: this process has long imported everything
    proc = python_m_bikemodels(tmp_path, subprocess_env, *argv, python_options=("-X", "importtime"))
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.startswith("bikemodels " if argv == ["--version"] else "usage: bikemodels ")
    imported = {line.rsplit("|", 1)[1].strip() for line in proc.stderr.splitlines()
                if line.startswith("import time:") and "|" in line}
    assert "bikemodels.cli" in imported  # the listing is what was read
    heavy = sorted(m for m in imported if m.split(".")[0] in HEAVY or m.startswith(COMPILED))
    assert heavy == [], heavy


def test_python_m_bikemodels_cli_refuses_an_unknown_option(tmp_path, subprocess_env):
    # a subprocess: `python -m bikemodels.cli` is an entry point of its own
    proc = subprocess.run([sys.executable, "-m", "bikemodels.cli", "stability", "--bogus"],
                          capture_output=True, text=True, cwd=tmp_path, env=subprocess_env,
                          timeout=120)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "--bogus" in proc.stderr


@pytest.mark.parametrize("argv", [["--help"]] + [[command, "--help"] for command in COMMANDS],
                         ids=" ".join)
def test_help_is_plain_text(run_bikemodels, argv):
    proc = run_bikemodels(*argv)
    assert proc.returncode == 0 and proc.stderr == ""
    assert "``" not in proc.stdout and ":func:" not in proc.stdout and ":class:" not in proc.stdout
