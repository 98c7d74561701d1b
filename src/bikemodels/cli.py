"""The ``bikemodels`` command: ``stability``, ``optimize``, ``sweep``, ``recovery``, ``tyre``.

Each subcommand lives in its own module exposing ``add_parser(subparsers)``,
which registers the parser and sets ``func`` to a callable taking the parsed
arguments and returning an exit code. Bad input is a one-line error on
stderr and exit code 2, never a traceback, with nothing on stdout. Warnings
(e.g. an inertia accepted as measurement error) are one line each on
stderr, once.
"""
from __future__ import annotations

import argparse
import re
import sys
import warnings

from . import __version__
from .errors import BikemodelsError

DESCRIPTION = """\
Bicycle dynamics from the command line: the linear stability of the
Whipple bicycle with crowned tyres, crown radii chosen by optimisation or
swept over a grid, and Magic Formula tyre files.
Run 'bikemodels COMMAND --help' for a command's options."""

EPILOG = """\
examples:
  bikemodels stability --rear-crown 0.3 --plot eig.png
  bikemodels stability --params tests/data/bicycleparameters/BrowserBenchmark.txt --format json
  bikemodels optimize --objective min-weave-speed --vary rcR=0:0.3 --vary rcF=0:0.2 --constraint "capsize_speed>=6"
  bikemodels tyre src/bikemodels/tyre/data/bicycle_47-622.tir --fz 300,800"""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line, exit 2
        sys.stderr.write(f"{self.prog}: error: {' '.join(message.split())}\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    """The ``bikemodels`` parser with every subcommand registered (also what
    the docs' CLI reference renders).

    Returns
    -------
    argparse.ArgumentParser
        Its errors are one line on stderr and exit code 2.
    """
    from .whipple import cli as whipple_cli
    from .tyre import cli as tyre_cli
    from .whipple import cli_optimize, cli_recovery, cli_sweep
    from .braking import cli as braking_cli
    from .braking import cli_calibrate, cli_study
    from .fmu import cli as fmu_cli

    parser = _Parser(prog="bikemodels", description=DESCRIPTION, epilog=EPILOG,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"bikemodels {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser,
                                metavar="COMMAND")
    whipple_cli.add_parser(sub)
    tyre_cli.add_parser(sub)
    cli_optimize.add_parser(sub)
    cli_sweep.add_parser(sub)
    cli_recovery.add_parser(sub)
    braking_cli.add_parser(sub)
    cli_calibrate.add_parser(sub)
    cli_study.add_parser(sub)
    fmu_cli.add_parser(sub)
    # help is plain text: reST literals (``x``) read as 'x'
    for action in sub._choices_actions:
        action.help = _plain(action.help)
    for command in sub.choices.values():
        command.description = _plain(command.description)
        for action in command._actions:
            action.help = _plain(action.help)
    return parser


def _plain(text):
    return re.sub(r"``([^`]+)``", r"'\1'", text) if text else text


def main(argv=None) -> int:
    """Run the ``bikemodels`` command.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: the subcommand's (0 success, 1 a result with
        failures), or 2 for bad input, with one line on stderr naming the
        option or file. Warnings are one line each on stderr, once.
    """
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # named by the subcommand that refused them
        sys.stderr.write(f"bikemodels {args.command}: error: unrecognized arguments: "
                         f"{_one_line(' '.join(extra))}\n")
        return 2
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            code = int(args.func(args) or 0)
        except (BikemodelsError, OSError) as exc:
            sys.stderr.write(f"bikemodels {args.command}: error: {_one_line(exc)}\n")
            return 2
    seen = set()
    for item in caught:  # one line each, once (a set re-validated warns again)
        text = _one_line(item.message)
        if text not in seen:
            seen.add(text)
            sys.stderr.write(f"bikemodels {args.command}: warning: {text}\n")
    return code


def _one_line(message):
    return " ".join(str(message).split())


if __name__ == "__main__":
    raise SystemExit(main())
