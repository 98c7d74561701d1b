"""Running ``bikemodels`` in the test's own process.

A subprocess per case spent a second or more starting Python and importing
the models; in process the command runs as the installed script runs it,
through ``bikemodels.cli.main``. One subprocess smoke test per command keeps
the entry points themselves tested.
"""
from typing import NamedTuple

import pytest

from bikemodels.cli import main


class Outcome(NamedTuple):
    """What a run of the command gave, named as subprocess.run names it."""
    returncode: int
    stdout: str
    stderr: str


@pytest.fixture
def run_bikemodels(capfd):
    """``run_bikemodels(*argv)``: ``bikemodels ARGV...`` run through ``main``.

    The exit code is main's return value, or the code of the SystemExit that
    argparse raises (its errors, --help, --version). capfd, not capsys: what
    compiled code writes to the file descriptors counts as output too.
    """
    def run(*argv) -> Outcome:
        capfd.readouterr()  # only this run's output
        try:
            code = main([str(arg) for arg in argv])
        except SystemExit as exc:
            code = exc.code
        out, err = capfd.readouterr()
        return Outcome(code, out, err)

    return run
