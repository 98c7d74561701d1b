"""``bikemodels brake-study``: braking manoeuvres over riders x frames x grips x speeds x pressure inputs.

    bikemodels brake-study [--riders all|NAME,...|sample:N[:SEED]] [--frames FILE,...]
                           --grips all|NAME,... --speeds KMH,... --pressure SPEC[;SPEC...]
                           [--road FILE|bump:HEIGHT,LENGTH,POSITION]
                           [--workers N | --scheduler ADDRESS]
                           [--format table|csv|json|parquet] [-o FILE] [--plot FILE]

One row per run, each the run of ``bikemodels brake`` with the same inputs:
the inputs, the outcome (nose-over, lift and land, rear lifted, front
lock-up, stands, rolling: see bikemodels.braking.studies), the event times
[s from the start of braking], stopping distance [m], final speed [m/s],
peak deceleration [m/s^2], peak pitch rate [rad/s], peak rear lift height
[m] and the run's wall time [s].

--riders: the shipped riders (all, the default: test_rider and the ANSUR II
5th/50th/95th percentile men and women), names or rider TOML files, or
sample:N[:SEED], N riders drawn from ANSUR II (bikemodels.braking.rider_sample;
a drawn rider who cannot sit on the bike is drawn again, counted on stderr).
--frames: frame TOML files, each an axis value (default: the test bike
scaled to each rider's frame size). --pressure: as for ``bikemodels brake``,
several separated by ';', and any trapezoid field a range LO..HI/N (N
values, ends included): trapezoid:300..1500/13,100,1.0 is 13 rise rates.

Runs in this process by default, on a local Dask cluster of N
single-threaded workers with --workers N, or on a running scheduler;
progress on stderr. A run that fails is a row with its error and the
command exits 1, every other row kept. --format parquet needs -o FILE and
pyarrow (pip install 'bikemodels[parquet]'). -o FILE: the table into FILE
(written whole or not at all) instead of stdout. --plot FILE: for named
riders the braking envelope, one panel per rider and speed: pressure rise
rate x grip (x speed for one grip), dots coloured by outcome, contours of
the stopping distance; for sampled riders the fraction that noses over
against the rise rate, per grip (both need two rise rates or more).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

# Light modules only: the study (pandas, the model) is imported by run_cli.
from ..cli_output import progress_printer, write_result
from ..errors import BikemodelsError

FORMATS = ("table", "csv", "json", "parquet")
# the columns of --format table (every column is in csv, json and parquet)
TABLE_COLUMNS = ["rider", "frame_size", "grip", "speed_kmh", "pressure", "outcome",
                 "front_lockup_time", "rear_liftoff_time", "rear_landing_time", "nose_over_time",
                 "stopping_distance", "peak_deceleration", "peak_pitch_rate",
                 "peak_rear_lift_height", "wall_time"]


def add_parser(subparsers):
    """Register the ``brake-study`` command and its options.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``bikemodels`` command's subcommands (``build_parser``); the new
        parser's ``func`` is set to :func:`run_cli`.

    Returns
    -------
    argparse.ArgumentParser
        The ``brake-study`` parser.
    """
    parser = subparsers.add_parser("brake-study", help=__doc__.splitlines()[0],
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--riders", default="all", metavar="all|NAME,...|sample:N[:SEED]",
                        help="riders (default all shipped riders)")
    parser.add_argument("--frames", metavar="FILE,...",
                        help="frame TOML files (default: the test bike scaled to each rider)")
    parser.add_argument("--grips", required=True, metavar="all|NAME,...",
                        help="road grips: good, normal, bad, worst, or all")
    parser.add_argument("--speeds", required=True, metavar="KMH,...",
                        help="target speeds [km/h], as for 'bikemodels brake --speed'")
    parser.add_argument("--pressure", required=True, metavar="SPEC[;SPEC...]",
                        help="front brake pressure inputs: FILE or "
                             "trapezoid:RATE,LEVEL,HOLD[,RELEASE], a field may be LO..HI/N")
    parser.add_argument("--road", metavar="FILE|bump:HEIGHT,LENGTH,POSITION",
                        help="road height profile of every run [m] (default: flat)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local Dask cluster of N workers")
    where.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler")
    parser.add_argument("--format", choices=FORMATS, default="table")
    parser.add_argument("-o", "--output", metavar="FILE", help="write the table to FILE")
    parser.add_argument("--plot", metavar="FILE",
                        help="braking envelope per rider, or the nose-over fraction of "
                             "sampled riders (.png, .pdf, .svg)")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    parser.set_defaults(func=run_cli)
    return parser


def run_cli(args) -> int:
    """Run ``bikemodels brake-study`` on parsed arguments: the braking study over riders x frames x grips x speeds x pressure inputs, one row per run (stdout or ``-o FILE``), the figure with ``--plot``.

    Parameters
    ----------
    args : argparse.Namespace
        The options of the ``brake-study`` parser (see the CLI reference).

    Returns
    -------
    int
        The exit code: 0, or 1 if any run failed (its row has the error).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Bad input, naming the option or the file and line; nothing is left half-written (``bikemodels.cli.main`` prints it as one line, exit 2).
    """
    from .studies import pressure_specs, study

    _check_output(args)  # before any computing
    if args.plot is not None:
        from .study_plot import check_plot_inputs
        check_plot_inputs(args.plot, pressure_specs(args.pressure))
    progress = None if args.quiet else progress_printer(sys.stderr, "brake-study")
    res = study(args.riders, args.grips, args.speeds, args.pressure, frames=args.frames,
                road=args.road, workers=args.workers, scheduler=args.scheduler,
                progress=progress)
    made = []
    if args.plot is not None:  # the figure first, whole or not at all
        from .study_plot import plot_study
        plot_study(res, args.plot)
        made.append(args.plot)
    if args.output is not None:
        try:
            _write_file(res.frame, args.format, Path(args.output))
        except BaseException:
            _remove(made)  # a failed command leaves no file behind
            raise
    else:
        write_result(_text(res.frame, args.format), made)
    if made:
        sys.stderr.write(f"plot written to {args.plot}\n")
    if res.redraws:
        sys.stderr.write(f"bikemodels brake-study: {res.redraws} sampled rider(s) could not sit "
                         f"on the bike (pedals or grips out of reach) and were drawn again\n")
    failed = res.failed
    if len(failed):
        sys.stderr.write(f"bikemodels brake-study: {len(failed)} of {len(res.frame)} runs "
                         f"failed (their error column): {failed['error'].iloc[0]}\n")
        return 1
    return 0


def _check_output(args):
    if args.format == "parquet":
        if args.output is None:
            raise BikemodelsError("--format parquet: give -o FILE (parquet is binary)")
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise BikemodelsError("--format parquet needs pyarrow: "
                                  "pip install 'bikemodels[parquet]'") from None
    if args.output is not None:
        path = Path(args.output)
        if str(args.output).strip() == "" or path.is_dir():
            raise BikemodelsError(f"-o {args.output!r}: not a file name")
        folder = path.parent if str(path.parent) else Path(".")
        if not folder.is_dir() or not os.access(folder, os.W_OK | os.X_OK):
            raise BikemodelsError(f"-o {args.output}: directory {str(folder)!r} is missing "
                                  f"or not writable")


def _text(frame, fmt) -> str:
    if fmt == "csv":
        return frame.to_csv(index=False, float_format="%.9g")
    if fmt == "json":
        # every digit of the floats (to_json keeps 15), NaN as null
        rows = frame.astype(object).where(frame.notna(), None).to_dict(orient="records")
        return json.dumps({"rows": rows}) + "\n"
    shown = frame[TABLE_COLUMNS + (["error"] if (frame["error"] != "").any() else [])]
    return shown.to_string(index=False, float_format=lambda x: f"{x:.4g}", na_rep="-") + "\n"


def _write_file(frame, fmt, path):
    """The table into ``path`` through a sibling temporary file: whole or not at all."""
    folder = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=folder)
    try:
        if fmt == "parquet":
            os.close(fd)
            frame.to_parquet(tmp, index=False)
        else:
            with os.fdopen(fd, "w", encoding="utf-8", newline="") as stream:
                stream.write(_text(frame, fmt))
        mask = os.umask(0o022)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)  # mkstemp makes 0600; a new file gets 0666 & ~umask
        os.replace(tmp, path)
    except BaseException as exc:
        os.unlink(tmp)
        if isinstance(exc, OSError):
            raise BikemodelsError(f"-o {path}: cannot write: {exc.strerror or exc}") from None
        raise


def _remove(paths):
    for path in paths:
        try:
            os.unlink(path)
        except OSError:
            pass

