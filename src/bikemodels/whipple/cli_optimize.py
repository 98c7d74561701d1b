"""``bikemodels optimize``: choose parameters (crown radii, ...) for self-stability by IPOPT.

Exit codes: 0 converged; 1 infeasible or failed (the result, with IPOPT's
reason, is still printed); 2 bad input (one line on stderr, nothing on stdout).
"""
from __future__ import annotations

import json
import sys

# Light modules only: the optimiser (CasADi) and the model are imported by
# run(), so that `bikemodels --help` starts fast.
from ..errors import BikemodelsError


def add_parser(subparsers):
    """Register the ``optimize`` command and its options.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``bikemodels`` command's subcommands (``build_parser``); the new
        parser's ``func`` is set to :func:`run`.

    Returns
    -------
    argparse.ArgumentParser
        The ``optimize`` parser.
    """
    parser = subparsers.add_parser(
        "optimize", help="optimise parameters for self-stability (IPOPT via CasADi)",
        description=__doc__.splitlines()[0])
    parser.add_argument("--objective", required=True,
                        metavar="min-weave-speed|max-stable-range[:VMAX]|max-margin:V1:V2")
    parser.add_argument("--vary", action="append", required=True, metavar="NAME=LO:HI",
                        help="a parameter to optimise and its bounds (repeatable)")
    parser.add_argument("--constraint", action="append", default=[], metavar="QUANTITY>=X",
                        help="capsize_speed>=X, capsize_speed<=X, weave_speed>=X or weave_speed<=X")
    parser.add_argument("--params", metavar="FILE", help="parameter file (default: benchmark)")
    parser.add_argument("--starts", type=int, default=4, help="number of starts (default 4)")
    parser.add_argument("--max-iter", type=int, default=300, help="IPOPT iterations per start")
    parser.add_argument("--format", choices=("table", "json"), default="table")
    parser.add_argument("--plot", metavar="FILE", help="eigenvalues of the optimum (png, pdf, svg)")
    parser.set_defaults(func=run)
    return parser


def _fmt(x):
    return "none" if x is None else f"{x:.10g}"


def _table(res):
    lines = [f"status:        {res.status} ({res.reason})",
             f"objective:     {res.objective_name} = {_fmt(res.objective)}"]
    lines += [f"  {name:<12} {value:.10g}" for name, value in res.optimum.items()]
    end = res.checks.get("check_grid", [0, float("inf")])[1]
    ranges = "; ".join(f"{lo:.6g} to {hi:.6g}" + ("+ (end of scan)" if hi >= end else "")
                       for lo, hi in res.stable_ranges)
    unit = lambda x: "none in the scan" if x is None else f"{x:.10g} m/s"  # noqa: E731
    lines += [f"weave speed:   {unit(res.weave_speed)}",
              f"capsize speed: {unit(res.capsize_speed)}",
              f"stable ranges: {ranges + ' m/s' if ranges else 'none'} "
              f"(eigenvalue route, scan 0-{end:g} m/s)",
              "active bounds and constraints (multiplier):"]
    lines += [f"  {name}: {m['multiplier']:.6g}" for name, m in res.multipliers.items()] or ["  none"]
    lines.append(f"starts ({len(res.starts)}): " + ", ".join(
        f"{s.status} in {s.iterations} it -> {_fmt(s.objective)}" for s in res.starts))
    return "\n".join(lines)


def run(args) -> int:
    """Run ``bikemodels optimize`` on parsed arguments: the parameters that optimise the objective under the constraints (IPOPT), printed as a table or json.

    Parameters
    ----------
    args : argparse.Namespace
        The options of the ``optimize`` parser (see the CLI reference).

    Returns
    -------
    int
        The exit code: 0 converged; 1 infeasible or failed (the result is still printed).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Bad input, naming the option or the file and line; nothing is left half-written (``bikemodels.cli.main`` prints it as one line, exit 2).
    """
    from ..cli_output import write_result
    from .optimize import optimize
    from .parameters import WhippleParameters
    from .plotting import check_plot_path
    from .readers import load_parameters

    if args.starts < 1 or args.max_iter < 1:
        raise BikemodelsError("--starts and --max-iter must be positive")
    if args.plot is not None:  # before any computing
        check_plot_path(args.plot)
    params = load_parameters(args.params) if args.params else WhippleParameters.benchmark()
    res = optimize(args.objective, args.vary, args.constraint, params,
                   starts=args.starts, max_iter=args.max_iter)
    text = json.dumps(res.to_dict(), indent=1) + "\n" if args.format == "json" \
        else _table(res) + "\n"
    made = []
    if args.plot is not None:
        from .plotting import plot_eigenvalues

        title = ", ".join(f"{k} = {v:.4g}" for k, v in res.optimum.items()) + f" ({res.status})"
        made.append(plot_eigenvalues(res.stability, args.plot, title=title))
    write_result(text, made)
    if made:  # said once it stands: a refused stdout removes it again
        sys.stderr.write(f"plot written to {args.plot}\n")
    return 0 if res.status == "converged" else 1
