"""The src layout: Python started in the checkout imports the installed,
compiled package; the uncompiled tree, if put on sys.path by hand, names the
cause and the cure instead of a bare "cannot import name"."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

from tests.paths import ROOT


def test_python_started_in_the_checkout_imports_the_installed_package():
    code = "import bikemodels, bikemodels._native.eigen as e; print(bikemodels.__file__)"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # as a user starts it
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, check=True, env=env)
    installed = Path(out.stdout.strip()).parent
    assert installed != ROOT / "src" / "bikemodels"
    assert not (ROOT / "bikemodels").exists()  # nothing at the root to shadow it


def test_uncompiled_tree_says_how_to_install(tmp_path):
    # a copy of the sources without any compiled extension, first on sys.path
    shutil.copytree(ROOT / "src" / "bikemodels", tmp_path / "bikemodels",
                    ignore=shutil.ignore_patterns("*.so", "*.pyd", "__pycache__"))
    out = subprocess.run([sys.executable, "-c", "from bikemodels.whipple import Whipple"],
                         cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode == 1
    last = out.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: bikemodels._native.whipple_toroidal is not compiled in "
                           f"{tmp_path}")
    assert "pip install ." in last


def test_installed_package_imports_its_extensions_and_refuses_unknown_names(tmp_path):
    code = ("import bikemodels._native as n\n"
            "print(n.eigen.__name__)\n"
            "try:\n    n.no_such_model\nexcept ImportError as e:\n    print(type(e).__name__, e.name)\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, check=True)
    assert out.stdout.split() == ["bikemodels._native.eigen", "ModuleNotFoundError",
                                  "bikemodels._native.no_such_model"]
