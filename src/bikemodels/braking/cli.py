"""``bikemodels brake``: one braking manoeuvre of the e-bike with a passive rider.

    bikemodels brake --speed KMH --pressure FILE|trapezoid:RATE,LEVEL,HOLD[,RELEASE]
                     --grip good|normal|bad|worst [--rider NAME|FILE] [--frame FILE]
                     [--tyre-front FILE.tir --tyre-rear FILE.tir]
                     [--road FILE|bump:HEIGHT,LENGTH,POSITION] [--sensors FILE]
                     [--format table|csv|json] [--plot FILE]

The bike (default the paper's test bike, frame 61 cm, scaled to the rider's
Table-1 frame size unless --frame is given) starts in its solved static
equilibrium rolling at --speed, rolls freely 0.2 s, then brakes the front
wheel with the pressure input (a CSV file with columns ``time [s]`` and
``pressure [bar]`` or ``[Pa]``, time 0 = start of braking; or a trapezoid:
rise RATE [bar/s] to LEVEL [bar], hold HOLD [s], release at RELEASE [bar/s]),
until the input ends, the bike stands or noses over. --road: a road height
profile (CSV ``x [m],z [m]``, or a cosine bump HEIGHT high and LENGTH long
starting POSITION ahead of the rear hub's start, all in m; flat road without).
--tyre-front, --tyre-rear: MF-Tyre property files, MF 5.2 or 6.x, one per
wheel (default the shipped 47-622 tyre); the radius and vertical stiffness
stay the frame's.
--sensors: the instruments' settings, a TOML file with a [sensors] table of
bikemodels.braking.SensorSpec's fields (pulse-wheel teeth, speed time-out,
pressure range and resolution, sample-and-hold rate, noise and seed; see
bikemodels.braking.sensors); without it the defaults, no hold, no noise.
The csv and json signals end with the readings (imu_fx, imu_fz,
imu_pitch_rate, front_wheel_pulses, rear_wheel_pulses, front_pulse_speed,
rear_pulse_speed, front_pressure_sensor, rear_pressure_sensor).

--format table (default): events and summary; csv: the signals (SI units,
header ``name [unit]``); json: {"events", "summary", "signals"}. --plot
writes the paper's figs. 7-9 layout (.png, .pdf, .svg).
"""
from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path

# Light modules only: the model, the manoeuvre (scipy, pandas) and the plots
# are imported by the functions that run the command, so that
# `bikemodels --help` starts fast.
from ..cli_output import write_result
from ..errors import BikemodelsError, ParameterError
from ..tyre.grip_surfaces import GRIP_SURFACES

GRIP_HELP = "road grip (good = dry asphalt, normal = dry concrete, bad = wet asphalt, worst = wet cobblestone)"


def add_parser(subparsers):
    """Register the ``brake`` command and its options.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``bikemodels`` command's subcommands (``build_parser``); the new
        parser's ``func`` is set to :func:`run_cli`.

    Returns
    -------
    argparse.ArgumentParser
        The ``brake`` parser.
    """
    parser = subparsers.add_parser("brake", help=__doc__.splitlines()[0], description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--speed", required=True, type=float, metavar="KMH",
                        help="target speed [km/h], at the start of the 0.2 s free roll "
                             "before braking")
    parser.add_argument("--pressure", required=True, metavar="FILE|trapezoid:RATE,LEVEL,HOLD[,RELEASE]",
                        help="front brake pressure input")
    parser.add_argument("--grip", required=True, choices=list(GRIP_SURFACES), help=GRIP_HELP)
    parser.add_argument("--rider", default="test_rider", metavar="NAME|FILE",
                        help="shipped rider (test_rider, male_p5 ... female_p95) or a TOML file")
    parser.add_argument("--frame", metavar="FILE", help="frame TOML (like data/frame_61.toml)")
    parser.add_argument("--tyre-front", metavar="FILE.tir",
                        help="front tyre, MF-Tyre property file (default: the shipped 47-622)")
    parser.add_argument("--tyre-rear", metavar="FILE.tir",
                        help="rear tyre, MF-Tyre property file (default: the shipped 47-622)")
    parser.add_argument("--road", metavar="FILE|bump:HEIGHT,LENGTH,POSITION",
                        help="road height profile [m] (default: flat)")
    parser.add_argument("--sensors", metavar="FILE",
                        help="instrument settings, TOML [sensors] table (default: "
                             "SensorSpec's defaults, no sample-and-hold, no noise)")
    parser.add_argument("--format", choices=("table", "csv", "json"), default="table")
    parser.add_argument("--plot", metavar="FILE", help="figure of the run (.png, .pdf, .svg)")
    parser.set_defaults(func=run_cli)
    return parser


def _rider(spec):
    from .riders import load_rider, rider

    if spec.endswith(".toml") or os.sep in spec or Path(spec).is_file():
        return load_rider(spec)
    return rider(spec)


def run_cli(args) -> int:
    """Run ``bikemodels brake`` on parsed arguments: one braking manoeuvre, its events and summary printed (table, csv or json), the figure with ``--plot``.

    Parameters
    ----------
    args : argparse.Namespace
        The options of the ``brake`` parser (see the CLI reference).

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
    from .inputs import pressure_input
    from .manoeuvre import Manoeuvre, run
    from .signals import UNITS
    from .model import BrakingModel
    from .parameters import assemble, load_frame
    from .road import road_input
    from .sensors import SensorSpec, load_sensor_spec

    from .limits import MAX_SPEED

    if not (math.isfinite(args.speed) and 0 < args.speed <= MAX_SPEED * 3.6):
        raise ParameterError("--speed", f"must lie in (0, {MAX_SPEED * 3.6:g}] km/h, "
                                        f"got {args.speed}")
    if args.plot is not None:  # before any computing
        try:
            check_figure_path(args.plot)
        except BikemodelsError as exc:
            raise ParameterError("--plot", str(exc)) from None
    series = pressure_input(args.pressure)
    road = road_input(args.road) if args.road else None
    sensors = load_sensor_spec(args.sensors) if args.sensors else SensorSpec()
    rider = _rider(args.rider)
    frame = load_frame(args.frame) if args.frame else None
    params = assemble(rider, frame=frame, grip=args.grip, fit_frame_size=frame is None,
                      tyre_front=args.tyre_front, tyre_rear=args.tyre_rear)
    model = BrakingModel(params, road=road)
    result = run(model, Manoeuvre(args.speed / 3.6, series, sensors=sensors))
    if args.format == "json":
        text = json.dumps(result.to_dict()) + "\n"
    elif args.format == "csv":
        # renamed in a copy: the plot below reads the signals by their names
        df = result.signals.rename(columns=lambda c: f"{c} [{UNITS[c]}]")
        text = df.to_csv(index=False, float_format="%.9g")
    else:
        text = _table(result, rider, args)
    made = []
    if args.plot is not None:
        from .plotting import plot_manoeuvre  # written whole or not at all
        plot_manoeuvre(result, args.plot, f"{rider.name}, {args.grip} grip, "
                                          f"{args.speed:g} km/h, {series.name}")
        made.append(args.plot)
    write_result(text, made)
    return 0


def _table(result, rider, args) -> str:
    lines = []
    s, e = result.summary, result.events
    lines.append(f"rider {rider.name}, grip {args.grip}, {args.speed:g} km/h "
                 f"(ended: {result.stats['ended_by']})")
    lines.append(f"  total mass {s['total_mass']:.2f} kg, COM height {s['com_height']:.3f} m, "
                 f"COM behind front contact {s['com_to_front_contact']:.3f} m, "
                 f"quasi-static lift-off at {s['nose_over_deceleration_quasi_static']:.2f} m/s^2")
    lines.append("events (time from the start of braking)")
    for name in ("front_lockup", "rear_liftoff", "rear_landing", "nose_over"):
        ev = e[name]
        if ev is None:
            lines.append(f"  {name:13s} none")
            continue
        extra = ", ".join(f"{k} {v:.3f}" for k, v in ev.items() if k != "time")
        lines.append(f"  {name:13s} {ev['time']:.4f} s  ({extra})")
    lines.append("summary")
    for key in ("stopping_distance", "final_speed", "peak_deceleration", "peak_pitch_rate",
                "peak_rear_lift_height"):
        lines.append(f"  {key:22s} {s[key]:.4f}")
    return "".join(line + "\n" for line in lines)
