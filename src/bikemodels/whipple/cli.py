"""``bikemodels stability``: weave and capsize speeds, stable range, eigenvalues.

Critical speeds, stable ranges and the plot come from a scan in 1 cm/s steps
from START to STOP of --speeds (STOP included even when it is not on the
listing grid); the table, CSV and JSON list the eigenvalues at the requested
speeds. Mode labels do not depend on the listing grid.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import sys

# Light modules only: numpy, the analysis and the model are imported by the
# functions that run the command, so that `bikemodels --help` starts fast.
from ..errors import BikemodelsError, ParameterError
from .stability_limits import MAX_SPEED, MAX_SPEEDS, SCAN_STEP

FINE_STEP = SCAN_STEP  # m/s

DESCRIPTION = """\
Linear stability of the Whipple bicycle with crowned (toroidal) tyres:
weave and capsize speeds (Meijaard et al. 2007 definitions), self-stable
speed ranges, and the eigenvalues by mode (weave, capsize, caster).

Critical speeds, stable ranges and the plot come from a scan in 1 cm/s
steps from START to STOP of --speeds (STOP included even when it is not on
the listing grid); the eigenvalues are listed at the requested speeds.
Mode labels do not depend on the listing grid. Bad input: one line on
stderr, exit code 2."""

EPILOG = """\
examples:
  bikemodels stability --rear-crown 0.3 --plot eig.png
      table for the benchmark with a 0.3 m rear crown, and the figure
  bikemodels stability --params tests/data/bicycleparameters/BrowserBenchmark.txt --format json
      a measured bicycle from BicycleParameters, as JSON
  bikemodels stability --front-crown 0.1 --speeds 0:15:1 --format csv
      eigenvalues at 0, 1, ..., 15 m/s, one CSV row per speed"""


def add_parser(subparsers):
    """Register the ``stability`` command and its options.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``bikemodels`` command's subcommands (``build_parser``); the new
        parser's ``func`` is set to :func:`run`.

    Returns
    -------
    argparse.ArgumentParser
        The ``stability`` parser.
    """
    parser = subparsers.add_parser(
        "stability", help="linear stability of the Whipple bicycle with crowned tyres",
        description=DESCRIPTION, epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    # "--speeds -5:5:1" is a value, not an unknown option (argparse only
    # recognises single negative numbers as values)
    parser._negative_number_matcher = re.compile(r"^-\.?\d")
    parser.add_argument(
        "--params", metavar="FILE",
        help="parameter file: .toml, .yaml/.yml, or a BicycleParameters <Bike>Benchmark.txt "
             "(default: the Meijaard 2007 benchmark bicycle)")
    parser.add_argument(
        "--rear-crown", type=crown_list, metavar="M[,M...]",
        help="rear tyre crown radius [m], 0 = knife edge; overrides the file's rcR; "
             "several (0,0.1,0.3): one table section per crown radius and their real "
             "parts overlaid in the figure (default: the file's rcR, else 0)")
    parser.add_argument(
        "--front-crown", type=crown_list, metavar="M[,M...]",
        help="front tyre crown radius [m], 0 = knife edge; overrides the file's rcF; "
             "several as for --rear-crown (every pair with the rear ones) (default: the "
             "file's rcF, else 0)")
    parser.add_argument(
        "--speeds", default="0:10:0.5", metavar="START:STOP:STEP",
        help="forward speeds [m/s] START, START+STEP, ... up to STOP at which the "
             "eigenvalues are listed; START = STOP lists one speed; the critical speeds "
             "come from a 1 cm/s scan of START to STOP (default 0:10:0.5; |speed| <= "
             f"{MAX_SPEED:g} m/s, at most {MAX_SPEEDS} listed)")
    parser.add_argument(
        "--format", choices=("table", "json", "csv"), default="table",
        help="output on stdout: a table (default); JSON with weave_speed, capsize_speed "
             "[m/s or null], stable_ranges, speeds, eigenvalues [[real, imag] 1/s], modes, "
             "matrices, g, parameters; or CSV with one row per listed speed")
    parser.add_argument(
        "--plot", metavar="FILE",
        help="also write the eigenvalues-against-speed figure of the 1 cm/s scan; the "
             "format follows the extension: .png, .pdf or .svg (default: no figure)")
    parser.add_argument(
        "--strict-inertia", action="store_true",
        help="refuse inertias whose principal moments break I1 + I2 >= I3 (default: "
             "accept them with a warning, as measured inertias of flat bodies do)")
    parser.set_defaults(func=run)
    return parser


def parse_speeds(text: str):
    """The speeds of a ``--speeds`` value 'START:STOP:STEP'.

    START, START+STEP, ... while <= STOP; START = STOP gives that one speed.

    Parameters
    ----------
    text : str
        'START:STOP:STEP', three numbers [m/s] with START <= STOP, STEP > 0
        and |speed| <= stability.MAX_SPEED.

    Returns
    -------
    speeds : numpy.ndarray
        The listed speeds [m/s] (the last one never past STOP).
    stop : float
        STOP [m/s], where the scan for critical speeds ends (it need not be
        on the listing grid).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Naming ``--speeds``: not three numbers, not finite, START > STOP,
        STEP <= 0, a speed beyond stability.MAX_SPEED, or more than
        stability.MAX_SPEEDS speeds.
    """
    import numpy as np

    parts = text.split(":")
    if len(parts) != 3:
        raise BikemodelsError(f"--speeds must be START:STOP:STEP, got {text!r}")
    try:
        start, stop, step = (float(x) for x in parts)
    except ValueError:
        raise BikemodelsError(f"--speeds must be three numbers START:STOP:STEP [m/s], "
                              f"got {text!r}") from None
    if not all(math.isfinite(x) for x in (start, stop, step)) or step <= 0 or stop < start:
        raise BikemodelsError(f"--speeds needs finite START <= STOP and STEP > 0, got {text!r}")
    limit = MAX_SPEED
    if max(abs(start), abs(stop)) > limit:
        raise BikemodelsError(f"--speeds {text!r}: speeds must lie within +/-{limit:g} m/s")
    count = math.floor((stop - start) / step * (1 + 1e-12) + 1e-9) + 1
    if count > MAX_SPEEDS:
        raise BikemodelsError(f"--speeds {text!r} lists {count} speeds; at most "
                              f"{MAX_SPEEDS}")
    speeds = start + step * np.arange(count)
    speeds[-1] = min(speeds[-1], stop)  # no rounding past STOP (0:0.3:0.1)
    return speeds, stop


def crown_list(text: str):
    """The crown radii of a ``--rear-crown`` or ``--front-crown`` value (argparse's ``type``).

    Parameters
    ----------
    text : str
        'M[,M...]': comma-separated crown radii [m]; their range is checked
        with the parameters (:func:`with_crown`), not here.

    Returns
    -------
    list of float
        The radii [m], in the order given.

    Raises
    ------
    argparse.ArgumentTypeError
        An item that is not a number, or more than :data:`MAX_CROWNS` radii
        (argparse reports it as the option's error, exit 2).
    """
    values = []
    for item in text.split(","):
        try:
            values.append(float(item))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"crown radii must be numbers M[,M...] [m], got {text!r}") from None
    if len(values) > MAX_CROWNS:
        raise argparse.ArgumentTypeError(f"at most {MAX_CROWNS} crown radii, got {len(values)}")
    return values


#: Most crown radii per option: each one a table section and a set of curves.
MAX_CROWNS = 20


def crown_pairs(params, rear, front):
    """Every pair of the --rear-crown and --front-crown lists.

    Parameters
    ----------
    params : ~bikemodels.whipple.parameters.WhippleParameters
        Whose own rcR, rcF stand in for a list not given.
    rear : list of float or None
        The rear crown radii [m] (:func:`crown_list`); None: the parameters'
        own rcR.
    front : list of float or None
        The front crown radii [m]; None: the parameters' own rcF.

    Returns
    -------
    list of tuple
        [(rcR, rcF), ...] [m], every rear radius with every front one,
        rear-major.
    """
    rears = rear if rear is not None else [params.rcR]
    fronts = front if front is not None else [params.rcF]
    return [(r, f) for r in rears for f in fronts]


def with_crown(params, option, name, value, strict=False):
    """``params`` with one crown radius set, a bad value told as the option's.

    Parameters
    ----------
    params : ~bikemodels.whipple.parameters.WhippleParameters
        The parameters to change (left unchanged).
    option : str
        The option that gave the value ('--rear-crown', '--front-crown'),
        for the message.
    name : str
        The parameter: 'rcR' or 'rcF'.
    value : float
        The crown radius [m].
    strict : bool, optional
        Refuse inertias that break the triangle inequality (``--strict-inertia``).

    Returns
    -------
    ~bikemodels.whipple.parameters.WhippleParameters
        The new set.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``name``, the message starting with the option and the value:
        a radius outside its physical range.
    """
    try:
        return params.replace(**{name: value}, strict_inertia=strict)
    except ParameterError as exc:
        raise ParameterError(name, f"{option} {value:g}: "
                             + str(exc).split(": ", 1)[1]) from None


def base_parameters(args):
    """The parameter set of ``--params`` (default the Meijaard 2007 benchmark).

    Parameters
    ----------
    args : argparse.Namespace
        With ``params`` (a file name or None) and ``strict_inertia``.

    Returns
    -------
    ~bikemodels.whipple.parameters.WhippleParameters

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        An empty file name; the readers' errors naming the file and line.
    """
    from .parameters import WhippleParameters
    from .readers import load_parameters

    strict = args.strict_inertia
    if args.params is None:
        params = WhippleParameters.benchmark()
    elif args.params.strip() == "":
        raise BikemodelsError("--params: the file name is empty")
    else:
        params = load_parameters(args.params, strict_inertia=strict)
    return params


def crowned_sets(args, params, strict=False):
    """One parameter set per crown pair of the --rear-crown x --front-crown lists.

    Parameters
    ----------
    args : argparse.Namespace
        With ``rear_crown`` and ``front_crown`` (lists of radii [m] or None).
    params : ~bikemodels.whipple.parameters.WhippleParameters
        The base set; a list not given keeps its crown radius.
    strict : bool, optional
        Refuse inertias that break the triangle inequality (``--strict-inertia``).

    Returns
    -------
    list of ~bikemodels.whipple.parameters.WhippleParameters
        In the order of :func:`crown_pairs`.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming rcR or rcF and the option: a radius outside its physical range.
    """
    sets = []
    for rear, front in crown_pairs(params, args.rear_crown, args.front_crown):
        one = params
        for option, name, value, given in (("--rear-crown", "rcR", rear, args.rear_crown),
                                           ("--front-crown", "rcF", front, args.front_crown)):
            if given is not None:
                one = with_crown(one, option, name, value, strict)
        sets.append(one)
    return sets


def _analyse(mats, speeds, scan_range, source):
    """stability.analyse, with a matrix error told in terms of the parameters."""
    from . import stability

    try:
        return stability.analyse(mats.M, mats.C1, mats.K0, mats.K2, mats.g, speeds,
                                 scan_range=scan_range)
    except ParameterError as exc:
        if exc.parameter not in ("M", "C1", "K0", "K2", "g"):
            raise
        detail = str(exc).split(": ", 1)[1]
        raise BikemodelsError(
            f"{source}: these parameters give a roll-steer mass matrix or stiffness that "
            f"double precision cannot analyse ({exc.parameter} {detail}); the masses, "
            "lengths and inertias differ by too many orders of magnitude") from None


def _fmt(x, unit="m/s"):
    return "none in range" if x is None else f"{x:.10g} {unit}"


def _ranges(ranges, lo, hi):
    if not ranges:
        return "none in range"
    out = []
    for a, b in ranges:
        a_text = f"{a:.6g}" + (" (start of scan)" if a <= lo else "")
        b_text = f"{b:.6g}" + ("+ (end of scan)" if b >= hi else "")
        out.append(f"{a_text} to {b_text}")
    return "; ".join(out) + " m/s"


def _weave_line(result):
    """The weave speed, or why there is none (keeping the fact visible)."""
    import numpy as np

    if result.weave_speed is not None:
        return _fmt(result.weave_speed)
    lo, hi = result.speed_range
    if lo == hi:
        return "none (one speed: nothing scanned)"
    stable = result.mode_stable_ranges.get("weave", [])
    if stable and stable[0][0] <= lo and stable[0][1] >= hi:
        at_lo = result.mode_values("weave")[0].real
        if result.speeds[0] == lo and np.nanmax(np.abs(at_lo)) <= 1e-12 * max(
                1.0, np.abs(result.eigenvalues[0]).max()):
            return (f"none in range (the weave is stable at every scanned speed above "
                    f"{lo:g} m/s, where its real part is 0: no crossing)")
        return f"none in range (the weave is stable at every scanned speed, {lo:g}-{hi:g} m/s)"
    return "none in range"


def _table(params, result, source, listing_note):
    import numpy as np

    lo, hi = result.speed_range
    lines = [
        f"Whipple bicycle, {source}; crown radii rear {params.rcR:g} m, front {params.rcF:g} m",
        (f"critical speeds from a {FINE_STEP * 100:g} cm/s scan of {lo:g} to {hi:g} m/s"
         if hi > lo else f"one speed, {lo:g} m/s: no scan, no critical speeds"),
        f"weave speed:       {_weave_line(result)}",
        f"capsize speed:     {_fmt(result.capsize_speed)}",
        f"self-stable range: {_ranges(result.stable_ranges, lo, hi)}",
        f"weave pair born:   {_fmt(result.double_root_speed)}",
        "",
        f"eigenvalues [1/s], real +/- imag, by mode, {listing_note}:",
    ]
    frame = result.to_dataframe()
    modes = ["weave_1", "weave_2", "capsize", "caster"]
    lines.append(f"{'v [m/s]':>8} " + " ".join(f"{m:>24}" for m in modes) + "  stable")
    for _, row in frame.iterrows():
        cells = []
        for m in modes:
            re, im = row[f"{m}_real"], row[f"{m}_imag"]
            cells.append(f"{'-':>24}" if np.isnan(re) else f"{re:>12.6f} {im:+10.6f}j")
        lines.append(f"{row['speed']:8.3f} " + " ".join(cells) + f"  {'yes' if row['stable'] else 'no'}")
    return "\n".join(lines)


def _listing_note(speeds, stop):
    if speeds.size == 1:
        return f"at {speeds[0]:g} m/s"
    step = speeds[1] - speeds[0]
    note = f"at {speeds[0]:g} to {speeds[-1]:g} m/s in steps of {step:g}"
    if speeds[-1] < stop - 1e-9 * max(1.0, abs(stop)):
        note += f" (the stop {stop:g} m/s is not on this grid; the scan goes to {stop:g})"
    return note


def _one_crown(params, mats, result, source, listing_speeds, stop, fmt):
    """The text of one crown pair, in --format ``fmt``."""
    if fmt == "json":
        out = result.to_dict()
        out["matrices"] = {k: v for k, v in mats.to_dict().items() if k != "g"}
        out["g"] = mats.g
        out["parameters"] = params.to_dict()
        return out
    if fmt == "csv":
        return result.to_dataframe()
    return _table(params, result, source, _listing_note(listing_speeds, stop)) + "\n"


def _several_crowns(sections, sets, fmt):
    """One output of several crown pairs: table sections one after the other,
    CSV rows with the crown radii in front, JSON {"crowns": [...]}."""
    if fmt == "json":
        return json.dumps({"crowns": sections}, indent=1, allow_nan=False) + "\n"
    if fmt == "csv":
        import pandas as pd

        frames = []
        for params, frame in zip(sets, sections):
            frame.insert(0, "front_crown", params.rcF)
            frame.insert(0, "rear_crown", params.rcR)
            frames.append(frame)
        return pd.concat(frames, ignore_index=True).to_csv(index=False)
    return "\n".join(sections)


def run(args) -> int:
    """Run ``bikemodels stability`` on parsed arguments: weave and capsize
    speeds [m/s], self-stable ranges and eigenvalues [1/s] per crown pair,
    on stdout in ``--format``, the figure with ``--plot``.

    Parameters
    ----------
    args : argparse.Namespace
        The options of the ``stability`` parser (see the CLI reference).

    Returns
    -------
    int
        The exit code, 0.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Bad input, naming the option or the file and line (``--plot`` is
        checked before anything is computed); ``bikemodels.cli.main`` prints
        it as one line, exit 2.
    """
    from . import stability
    from .model import Whipple
    from .plotting import check_plot_path, plot_eigenvalues, plot_real_parts

    listing_speeds, stop = parse_speeds(args.speeds)
    if args.plot is not None:
        check_plot_path(args.plot)  # before any computing
    base = base_parameters(args)
    sets = crowned_sets(args, base, args.strict_inertia)
    source = args.params or "Meijaard 2007 benchmark"
    scan = (float(listing_speeds[0]), float(stop))
    sections, fine = [], []
    for params in sets:
        mats = Whipple(params).linear_matrices()
        result = _analyse(mats, listing_speeds, scan, source)
        sections.append(_one_crown(params, mats, result, source, listing_speeds, stop,
                                   args.format))
        if args.plot is not None:
            fine.append(_analyse(mats, stability._steps(*scan), scan, source))
    if len(sets) == 1:
        params, text = sets[0], sections[0]
        if args.format == "json":
            text = json.dumps(text, indent=1, allow_nan=False) + "\n"  # RFC 8259: no NaN
        elif args.format == "csv":
            text = text.to_csv(index=False)
    else:
        text = _several_crowns(sections, sets, args.format)
    if args.plot is not None:
        if len(sets) == 1:
            title = f"rear crown {params.rcR:g} m, front crown {params.rcF:g} m"
            written = plot_eigenvalues(fine[0], args.plot, title=title)
        else:
            labels = [f"rear {p.rcR:g} m, front {p.rcF:g} m" for p in sets]
            written = plot_real_parts(fine, labels, args.plot, title=f"{source}: real parts "
                                      "of the eigenvalues by crown radii")
        sys.stderr.write(f"plot written to {written}\n")
    sys.stdout.write(text)
    return 0
