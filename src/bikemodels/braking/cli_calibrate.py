"""``bikemodels calibrate``: fit braking-model parameters to a measured run.

    bikemodels calibrate --measurement FILE.csv --fit NAME[,NAME...]
                         [--rider NAME|FILE] [--grip good|normal|bad|worst] [--frame FILE]
                         [--tyre-front FILE.tir] [--tyre-rear FILE.tir] [--sensors FILE]
                         [--speed KMH] [--bounds NAME=LO:HI]... [--sigma SIGNAL=VALUE]...
                         [--starts N] [--workers N] [--filter HZ]
                         [--format table|json] [--plot FILE]

The measurement is a CSV with a header naming each column with its unit:
``time [s]``, ``pressure [bar]`` (optionally ``rear pressure [bar]``) and
any of ``vehicle speed [km/h]``, ``front wheel speed [km/h]``, ``rear wheel
speed [km/h]``, ``pitch rate [deg/s]``, ``fork travel [mm]``, and the
instruments' ``imu fx [m/s^2]``, ``imu fz [m/s^2]``, ``imu pitch rate
[deg/s]``, ``front pulse speed [km/h]``, ``rear pulse speed [km/h]`` (SI
units and the pressure file's units too); time 0 is its first row, the
start of braking. --sensors: the test bike's instruments (a TOML [sensors]
table, as for ``brake``), whose readings the imu and pulse columns are
fitted against. The model (the rider on the test bike, as ``brake`` builds
it, with the --tyre-front/--tyre-rear MF-Tyre files) is driven by the
measured pressure; weighted least squares fits the --fit parameters (names
of the model's parameter vector, e.g. mu_pad, c_fork, k_fork, k_tyre, the
passive rider's k_arm, c_seat, ..., a tyre key without suffix such as
LMUX for both wheels, or posture geometry such as H_z, G_x)
within --bounds (default the braking limits; SI units) and, unless --speed
is given, the speed at the start of braking. --sigma: a signal's noise (SI
units, signal names as vehicle_speed; default estimated from the data).
--starts: fits from that many starts, the best kept. --workers: threads
for the finite-difference Jacobian's simulations (default: every core, at
most one per fitted parameter; 1: serial; the estimates do not depend on
it). --filter: low-pass measured and simulated signals alike before the
residual (a zero-phase Butterworth of that cutoff [Hz]; default none), for
signals that ring above what the fit should follow (an IMU near lock-up).

--format table (default): estimates with standard errors, the correlation
matrix, residual RMS per signal; json: the same as an object. A parameter
the data cannot identify (its effect below the noise, or correlated above
0.95 with another) is named in a warning on stderr. --plot writes the
measured-against-fitted figure (.png, .pdf, .svg). Calibration fits the
model to your bike and rider; it does not validate the model.
"""
from __future__ import annotations

import argparse
import json
import math

# Light modules only: the calibration (scipy, pandas, the compiled model)
# is imported by run_cli, so that `bikemodels calibrate --help` starts fast.
from ..cli_output import write_result
from ..errors import BikemodelsError, ParameterError
from ..tyre.grip_surfaces import GRIP_SURFACES
from .cli import GRIP_HELP, _rider


def add_parser(subparsers):
    """Register the ``calibrate`` command and its options.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``bikemodels`` command's subcommands (``build_parser``); the new
        parser's ``func`` is set to :func:`run_cli`.

    Returns
    -------
    argparse.ArgumentParser
        The ``calibrate`` parser.
    """
    parser = subparsers.add_parser("calibrate", help=__doc__.splitlines()[0],
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--measurement", required=True, metavar="FILE.csv",
                        help="measured run: time, pressure and measured signals")
    parser.add_argument("--fit", required=True, metavar="NAME[,NAME...]",
                        help="model parameters to fit, e.g. mu_pad,c_fork")
    parser.add_argument("--rider", default="test_rider", metavar="NAME|FILE",
                        help="shipped rider (test_rider, male_p5 ... female_p95) or a TOML file")
    parser.add_argument("--grip", default="good", choices=list(GRIP_SURFACES), help=GRIP_HELP)
    parser.add_argument("--frame", metavar="FILE", help="frame TOML (like data/frame_61.toml)")
    parser.add_argument("--tyre-front", metavar="FILE.tir",
                        help="front tyre, MF-Tyre property file (default: the shipped 47-622)")
    parser.add_argument("--tyre-rear", metavar="FILE.tir",
                        help="rear tyre, MF-Tyre property file (default: the shipped 47-622)")
    parser.add_argument("--sensors", metavar="FILE",
                        help="instrument settings, TOML [sensors] table (default: "
                             "bikemodels.braking.SensorSpec())")
    parser.add_argument("--speed", type=float, metavar="KMH",
                        help="speed at the start of braking [km/h] (default: fitted)")
    parser.add_argument("--bounds", action="append", default=[], metavar="NAME=LO:HI",
                        help="bounds of a fitted parameter (SI units); repeat for more")
    parser.add_argument("--sigma", action="append", default=[], metavar="SIGNAL=VALUE",
                        help="noise of a measured signal (SI units); repeat for more")
    parser.add_argument("--starts", type=int, default=1, metavar="N",
                        help="number of starts (default 1: the model's values)")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="threads for the Jacobian (default: every core, at most one per "
                             "fitted parameter; 1: serial)")
    parser.add_argument("--filter", type=float, metavar="HZ",
                        help="zero-phase low-pass cutoff [Hz] for measured and simulated "
                             "signals before the residual (default: none)")
    parser.add_argument("--format", choices=("table", "json"), default="table")
    parser.add_argument("--plot", metavar="FILE", help="measured-against-fitted figure")
    parser.set_defaults(func=run_cli)
    return parser


def _pairs(items, option, parse):
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ParameterError(option, f"expected NAME=VALUE, got {item!r}")
        try:
            out[name.strip()] = parse(value)
        except ValueError:
            raise ParameterError(option, f"cannot read {item!r}") from None
    return out


def _range(text):
    lo, sep, hi = text.partition(":")
    if not sep:
        raise ValueError(text)
    return float(lo), float(hi)


def run_cli(args) -> int:
    """Run ``bikemodels calibrate`` on parsed arguments: the named parameters fitted to a measured run, printed with their standard errors, the fit figure with ``--plot``.

    Parameters
    ----------
    args : argparse.Namespace
        The options of the ``calibrate`` parser (see the CLI reference).

    Returns
    -------
    int
        The exit code: 0.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Bad input, naming the option or the file and line; nothing is left half-written (``bikemodels.cli.main`` prints it as one line, exit 2).
    """
    from ..figures import check_figure_path
    from .calibration import calibrate
    from .limits import MAX_SPEED
    from .measurement import read_measurement_csv
    from .parameters import assemble, load_frame
    from .sensors import load_sensor_spec

    fit = [name.strip() for name in args.fit.split(",") if name.strip()]
    bounds = _pairs(args.bounds, "--bounds", _range)
    sigma = _pairs(args.sigma, "--sigma", float)
    if args.speed is not None and not (math.isfinite(args.speed)
                                       and 0 < args.speed <= MAX_SPEED * 3.6):
        raise ParameterError("--speed", f"must lie in (0, {MAX_SPEED * 3.6:g}] km/h, "
                                        f"got {args.speed}")
    if args.workers is not None and args.workers < 1:
        raise ParameterError("--workers", f"must be 1 or more (1: serial), got {args.workers}")
    if args.plot is not None:  # before any computing
        try:
            check_figure_path(args.plot)
        except BikemodelsError as exc:
            raise ParameterError("--plot", str(exc)) from None
    measurement = read_measurement_csv(args.measurement)
    sensors = load_sensor_spec(args.sensors) if args.sensors else None
    rider = _rider(args.rider)
    frame = load_frame(args.frame) if args.frame else None
    params = assemble(rider, frame=frame, grip=args.grip, fit_frame_size=frame is None,
                      tyre_front=args.tyre_front, tyre_rear=args.tyre_rear)
    try:
        cal = calibrate(params, measurement, fit, bounds=bounds or None, sigma=sigma or None,
                        speed=None if args.speed is None else args.speed / 3.6,
                        starts=args.starts, sensors=sensors, workers=args.workers,
                        filter_cutoff=args.filter)
    except ParameterError as exc:
        if exc.parameter != "filter_cutoff":
            raise
        raise ParameterError("--filter", str(exc).partition(": ")[2]) from None
    if args.format == "json":
        text = json.dumps(cal.to_dict()) + "\n"
    else:
        text = _table(cal, rider, args)
    made = []
    if args.plot is not None:
        from .plotting import plot_calibration
        plot_calibration(cal, args.plot, f"{measurement.name}: {rider.name}, {args.grip} grip, "
                                         f"fitted {', '.join(fit)}")
        made.append(args.plot)
    write_result(text, made)
    return 0


def _table(cal, rider, args) -> str:
    from .signals import UNITS

    lowpass = "" if cal.filter_cutoff is None else f", low-passed at {cal.filter_cutoff:g} Hz"
    lines = [f"calibration to {cal.measurement.name}: rider {rider.name}, grip {args.grip}"
             f"{lowpass}; {cal.simulations} simulations, reduced chi-square "
             f"{cal.reduced_chi_square:.3g}",
             "estimates (standard error; SI units, speed in m/s)"]
    width = max(len(n) for n in cal.names)
    for name in cal.names:
        flag = "  (not identifiable)" if name in cal.unidentifiable else ""
        lines.append(f"  {name:{width}s} {cal.estimates[name]:.6g} +- "
                     f"{cal.standard_errors[name]:.3g}{flag}")
    lines.append("correlation")
    lines.append("  " + " " * width + "".join(f" {n[:8]:>8s}" for n in cal.names))
    for name, row in zip(cal.names, cal.correlation):
        lines.append(f"  {name:{width}s}" + "".join(f" {x:8.3f}" for x in row))
    lines.append("residual RMS (noise sigma)")
    for signal, rms in cal.residual_rms.items():
        lines.append(f"  {signal:17s} {rms:.4g} {UNITS[signal]} ({cal.sigma[signal]:.3g})")
    return "".join(line + "\n" for line in lines)
