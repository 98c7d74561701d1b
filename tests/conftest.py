"""Shared fixtures. ``codegen`` (the symbolic derivation, not installed with the
wheel) and ``tests`` import from the checkout root, which pytest puts on
sys.path (``pythonpath`` in pyproject.toml); with the src layout that root
holds no ``bikemodels``, so the installed, compiled package is the one tested."""
import os

import pytest


@pytest.fixture
def subprocess_env():
    """os.environ with PYTHONPATH made absolute, for subprocesses run elsewhere."""
    env = dict(os.environ)
    if env.get("PYTHONPATH"):
        env["PYTHONPATH"] = os.pathsep.join(os.path.abspath(p) for p in env["PYTHONPATH"].split(os.pathsep))
    return env
