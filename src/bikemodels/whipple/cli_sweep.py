"""``bikemodels sweep``: weave/capsize speeds and self-stable ranges over a parameter grid.

Runs in this process by default, on a local Dask cluster with ``--workers N``
or on a running one with ``--scheduler ADDRESS``; progress on stderr.
"""
from __future__ import annotations

import json
import sys

# Light modules only: numpy, the sweep (pandas, Dask) and the model are
# imported by run(), so that `bikemodels --help` starts fast.
from ..errors import BikemodelsError


def add_parser(subparsers):
    """Register the ``sweep`` command and its options.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``bikemodels`` command's subcommands (``build_parser``); the new
        parser's ``func`` is set to :func:`run`.

    Returns
    -------
    argparse.ArgumentParser
        The ``sweep`` parser.
    """
    parser = subparsers.add_parser(
        "sweep", help="weave/capsize speeds and stable ranges over a parameter grid",
        description=__doc__.splitlines()[0])
    parser.add_argument("--vary", action="append", required=True, metavar="NAME=LO:HI:N",
                        help="a grid axis: N values from LO to HI (repeatable)")
    parser.add_argument("--speeds", default="0:10:0.05", metavar="START:STOP:STEP",
                        help="speeds [m/s] for the eigenvalues and the range searched (default 0:10:0.05)")
    parser.add_argument("--params", metavar="FILE", help="parameter file (default: benchmark)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local Dask cluster of N workers")
    where.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler")
    parser.add_argument("--format", choices=("csv", "json"), default="csv")
    parser.add_argument("--plot", metavar="FILE", help="contour plot of the first two axes")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    parser.set_defaults(func=run)
    return parser


def run(args) -> int:
    """Run ``bikemodels sweep`` on parsed arguments: weave and capsize speeds [m/s] and the self-stable range over a parameter grid, in this process or on Dask, the figure with ``--plot``.

    Parameters
    ----------
    args : argparse.Namespace
        The options of the ``sweep`` parser (see the CLI reference).

    Returns
    -------
    int
        The exit code: 0, or 1 if rows failed after retries (NaN in the table).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Bad input, naming the option or the file and line; nothing is left half-written (``bikemodels.cli.main`` prints it as one line, exit 2).
    """
    import numpy as np

    from .cli import parse_speeds
    from .parameters import WhippleParameters
    from .readers import load_parameters
    from .design_space import parse_axes
    from ..cli_output import progress_printer
    from .sweep import sweep
    from .sweep_plot import check_plot_path, plot_sweep
    from ..cli_output import write_result

    speeds, stop = parse_speeds(args.speeds)
    if stop > speeds[-1]:  # scan to the STOP given, as `stability` does
        speeds = np.append(speeds, stop)
    if speeds[0] < 0:
        raise BikemodelsError("--speeds must start at 0 or above")
    params = load_parameters(args.params) if args.params else WhippleParameters.benchmark()
    axes = parse_axes(args.vary, params)
    if args.plot is not None:
        check_plot_path(args.plot, axes)
    progress = None if args.quiet else progress_printer(sys.stderr, "sweep")
    res = sweep(axes, speeds, params, workers=args.workers, scheduler=args.scheduler,
                progress=progress)
    text = json.dumps(res.to_dict()) + "\n" if args.format == "json" \
        else res.frame.to_csv(index=False)
    made = []
    if args.plot is not None:
        plot_sweep(res, args.plot)
        made.append(args.plot)
    write_result(text, made)
    if made:  # said once it stands: a refused stdout removes it again
        sys.stderr.write(f"plot written to {args.plot}\n")
    if res.failed:
        lost = sum(hi - lo for lo, hi, _ in res.failed)
        sys.stderr.write(f"bikemodels sweep: {lost} of {len(res.frame)} rows failed after retries "
                         f"(NaN in the table): {res.failed[0][2]}\n")
        return 1
    return 0
