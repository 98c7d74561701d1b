"""``bikemodels recovery``: the largest kick a riderless bicycle recovers from,
over speed and crown radius (nonlinear simulations; see
:mod:`bikemodels.whipple.recovery_map`)."""
from __future__ import annotations

import argparse
import json
import re
import sys

# Light modules only: numpy, the model and the map are imported by run(),
# so that `bikemodels --help` starts fast.
from ..errors import BikemodelsError
from .cli import crown_list
from .recovery_thresholds import (COARSE_STEPS, DEFAULT_HORIZON, DEFAULT_MAX_KICK, FALL_ROLL,
                                  KICKS, RECOVERED_BAND, SETTLE_WINDOW, TOLERANCE_FRACTION)

DESCRIPTION = f"""\
Nonlinear recovery map of the Whipple bicycle with crowned tyres: from
upright steady rolling at each speed, one kick (an initial roll angle, or a
roll-rate or steer-rate impulse), then the nonlinear model without rider
torques. Recovered: |roll| and |steer| within {RECOVERED_BAND:g} rad over the last
{SETTLE_WINDOW:g} s of the horizon and still shrinking; fallen: |roll| reaching
{FALL_ROLL:g} rad or a wheel's normal force reaching zero. Per speed and kick
sign: the largest kick up to which every kick recovers (a coarse scan of
{COARSE_STEPS} kicks up to --max-kick, then bisection to {TOLERANCE_FRACTION:g} of it), the
first failing kick and why, and whether a larger kick recovers again
(gaps). Bad input: one line on stderr, exit code 2."""

EPILOG = """\
examples:
  bikemodels recovery --kick roll-rate --speeds 3:8:0.5 --rear-crown 0,0.1,0.3 --plot map.png
      the benchmark's roll-rate basin for three rear crown radii, and the figure
  bikemodels recovery --kick roll --speeds 4:6:0.5 --format csv
      the largest initial roll angle recovered from, one CSV row per speed"""


def add_parser(subparsers):
    """Register the ``recovery`` command and its options.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``bikemodels`` command's subcommands (``build_parser``); the new
        parser's ``func`` is set to :func:`run`.

    Returns
    -------
    argparse.ArgumentParser
        The ``recovery`` parser.
    """
    parser = subparsers.add_parser(
        "recovery", help="largest kick a riderless bicycle recovers from, over speed "
                         "and crown radius",
        description=DESCRIPTION, epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser._negative_number_matcher = re.compile(r"^-\.?\d")  # "--max-kick -1" is a value
    parser.add_argument("--kick", required=True, choices=list(KICKS),
                        help="the disturbance: an initial roll angle [rad], or a roll-rate "
                             "or steer-rate impulse [rad/s] from upright (required; no default)")
    parser.add_argument("--speeds", default="0:10:0.5", metavar="START:STOP:STEP",
                        help="forward speeds [m/s] START, START+STEP, ... up to STOP, from 0 "
                             "(default 0:10:0.5)")
    parser.add_argument("--params", metavar="FILE",
                        help="parameter file: .toml, .yaml/.yml, or a BicycleParameters "
                             "<Bike>Benchmark.txt (default: the Meijaard 2007 benchmark)")
    parser.add_argument("--rear-crown", type=crown_list, metavar="M[,M...]",
                        help="rear tyre crown radii [m], 0 = knife edge; one map curve each "
                             "(default: the file's rcR, else 0)")
    parser.add_argument("--front-crown", type=crown_list, metavar="M[,M...]",
                        help="front tyre crown radii [m], every pair with the rear ones "
                             "(default: the file's rcF, else 0)")
    parser.add_argument("--max-kick", type=float, metavar="X",
                        help="largest kick scanned, rad or rad/s (default: "
                             + ", ".join(f"{k} {v:g}" for k, v in DEFAULT_MAX_KICK.items()) + ")")
    parser.add_argument("--horizon", type=float, default=DEFAULT_HORIZON, metavar="S",
                        help=f"length of each simulation [s] (default {DEFAULT_HORIZON:g})")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="run on a local Dask cluster of N workers (default: threads "
                            "in this process)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on a running Dask scheduler, tcp://HOST:PORT (default: "
                            "threads in this process)")
    parser.add_argument("--format", choices=("table", "csv", "json"), default="table",
                        help="output on stdout: a table per crown pair (default), CSV with "
                             "one row per crown pair and speed, or JSON with the thresholds")
    parser.add_argument("--plot", metavar="FILE",
                        help="also write the recovered kick against speed, one curve per "
                             "crown pair, the linear self-stable ranges shaded; .png, .pdf "
                             "or .svg (default: no figure)")
    parser.set_defaults(func=run)
    return parser


def _table(result, source):
    unit = result.unit
    lines = [f"Recovery map, {result.kind} kick [{unit}], {source}",
             f"recovered: |roll|, |steer| <= {RECOVERED_BAND:g} rad over the last "
             f"{SETTLE_WINDOW:g} s of {result.horizon:g} s and shrinking; fallen: |roll| "
             f">= {FALL_ROLL:g} rad or a wheel's normal force zero",
             f"coarse scan of {COARSE_STEPS} kicks up to {result.max_kick:g} {unit}, then "
             f"bisection to {result.tolerance:g} {unit}; {result.simulations} simulations, "
             f"{result.seconds:.1f} s ({result.where})"]
    fail = lambda x: f"{'none':>10}" if x != x else f"{x:10.4g}"  # noqa: E731 (NaN: none failed)
    for (rear, front), rows in result.frame.groupby(["rear_crown", "front_crown"], sort=False):
        ranges = result.stable_ranges[(rear, front)]
        top = rows["speed"].max()
        text = "; ".join(f"{lo:.4g}-{hi:.4g}" + ("+" if hi >= top else "")
                         for lo, hi in ranges)
        text = f"{text} m/s" if text else "none in range"
        lines += ["", f"rear crown {rear:g} m, front crown {front:g} m; linear self-stable: "
                      f"{text}" + (" (+: to the last speed of the map)" if "+" in text
                                   else ""),
                  f"{'v [m/s]':>8} {'stable':>6} {'max Re':>8} {'+kick':>10} {'fails at':>10} "
                  f"{'-kick':>10} {'fails at':>10}  gaps  first failure (+)"]
        for _, r in rows.iterrows():
            gaps = "+" * bool(r.gaps_positive) + "-" * bool(r.gaps_negative) or "no"
            lines.append(f"{r.speed:8.3f} {'yes' if r.linear_stable else 'no':>6} "
                         f"{r.max_real:8.4f} {r.recovered_positive:10.4g} "
                         f"{fail(r.first_failing_positive)} {r.recovered_negative:10.4g} "
                         f"{fail(r.first_failing_negative)}  {gaps:<4}  {r.failure_positive}")
    return "\n".join(lines) + "\n"


def run(args) -> int:
    """Run ``bikemodels recovery`` on parsed arguments: the recovery map (the
    largest kick recovered from, rad or rad/s, per crown pair and speed
    [m/s]) on stdout in ``--format``, the figure with ``--plot``, in this
    process or on Dask.

    Parameters
    ----------
    args : argparse.Namespace
        The options of the ``recovery`` parser (see the CLI reference).

    Returns
    -------
    int
        The exit code: 0, or 1 if rows failed after retries (NaN in the
        table; the first reason on stderr).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Bad input, naming the option or the file and line (a speed below 0,
        an empty ``--params``, a bad crown radius, ``--max-kick`` or
        ``--horizon``; ``--plot`` is checked before anything is computed);
        ``bikemodels.cli.main`` prints it as one line, exit 2.
    """
    from ..cli_output import write_result
    from ..errors import ParameterError
    from .cli import crowned_sets, parse_speeds
    from .parameters import WhippleParameters
    from .readers import load_parameters
    from .recovery_map import recovery
    from .recovery_plot import check_plot_path, plot_recovery

    speeds, stop = parse_speeds(args.speeds)
    if speeds[0] < 0:
        raise BikemodelsError("--speeds must start at 0 or above")
    if args.plot is not None:
        check_plot_path(args.plot)  # before any computing
    if args.params is not None and args.params.strip() == "":
        raise BikemodelsError("--params: the file name is empty")
    base = load_parameters(args.params) if args.params else WhippleParameters.benchmark()
    sets = crowned_sets(args, base)  # each crown checked, named by its option
    rears = sorted({p.rcR for p in sets}, key=[p.rcR for p in sets].index)
    fronts = sorted({p.rcF for p in sets}, key=[p.rcF for p in sets].index)
    try:
        result = recovery(args.kick, speeds, base, rear_crowns=rears, front_crowns=fronts,
                          max_kick=args.max_kick, horizon=args.horizon, workers=args.workers,
                          scheduler=args.scheduler)
    except ParameterError as exc:  # told as the option that set it
        option = {"max_kick": "--max-kick", "horizon": "--horizon"}.get(exc.parameter)
        if option is None:
            raise
        raise BikemodelsError(f"{option}: {str(exc).split(': ', 1)[1]}") from None
    source = args.params or "Meijaard 2007 benchmark"
    if args.format == "json":
        text = json.dumps(result.to_dict(), indent=1) + "\n"
    elif args.format == "csv":
        text = result.frame.to_csv(index=False)
    else:
        text = _table(result, source)
    made = []
    if args.plot is not None:
        plot_recovery(result, args.plot, title=source)
        made.append(args.plot)
    write_result(text, made)
    if made:
        sys.stderr.write(f"plot written to {args.plot}\n")
    if result.failed:
        sys.stderr.write(f"bikemodels recovery: {len(result.failed)} of {len(result.frame)} "
                         f"rows failed after retries (NaN in the table): "
                         f"{result.failed[0][1]}\n")
        return 1
    return 0
