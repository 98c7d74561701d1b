import os

import pytest


@pytest.fixture
def subprocess_env():
    """os.environ with PYTHONPATH made absolute, for subprocesses run elsewhere."""
    env = dict(os.environ)
    if env.get("PYTHONPATH"):
        env["PYTHONPATH"] = os.pathsep.join(os.path.abspath(p) for p in env["PYTHONPATH"].split(os.pathsep))
    return env
