"""``bikemodels export-fmu``: a plant as an FMI co-simulation FMU, no Python inside.

    bikemodels export-fmu braking [--rider NAME|FILE] [--frame FILE] [--grip GRIP]
                                  [--speed KMH] [--road FILE|bump:HEIGHT,LENGTH,POSITION]
                                  [--sensors FILE] [--fmi 3|2] -o FILE
    bikemodels export-fmu whipple [--params FILE] [--rear-crown M] [--front-crown M]
                                  [--speed M/S] [--fmi 3|2] -o FILE

braking: the e-bike with a passive rider (as 'bikemodels brake': the rider,
frame, grip and road), started rolling steadily at --speed km/h (default
20) with the brakes released; inputs p_front, p_rear [Pa] (0 to 500 bar)
and T_drive [N m]; its outputs end with the instruments' readings (as
'bikemodels brake'), whose settings are parameters fixed after
initialization, their start values from --sensors (a TOML [sensors] table;
default: SensorSpec's, no sample-and-hold, no noise). whipple: the Whipple
bicycle with crowned tyres (as 'bikemodels stability': the parameter file
and crown radii), started upright at --speed m/s (default 5); inputs
T_roll, T_steer, T_R [N m].

One doStep(h) is one fixed step of the plant (ROS2 with step control, the
inputs held over the step); the start state is solved at export. --fmi: FMI
3.0 (default) or 2.0. The file is written whole or not at all. Bad input:
one line on stderr, exit code 2.
"""
from __future__ import annotations

import argparse
import math
import sys

from ..errors import BikemodelsError, ParameterError

OPTIONS = {  # the options of each model: (flag, attribute)
    "braking": (("--rider", "rider"), ("--frame", "frame"), ("--grip", "grip"),
                ("--road", "road"), ("--sensors", "sensors")),
    "whipple": (("--params", "params"), ("--rear-crown", "rear_crown"),
                ("--front-crown", "front_crown")),
}
MAX_BRAKING_SPEED = 72.0  # km/h, as bikemodels brake
MAX_WHIPPLE_SPEED = 100.0  # m/s, as bikemodels stability (stability.MAX_SPEED)


def add_parser(subparsers):
    """Register the ``export-fmu`` command and its options.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``bikemodels`` command's subcommands (``build_parser``); the new
        parser's ``func`` is set to :func:`run`.

    Returns
    -------
    argparse.ArgumentParser
        The ``export-fmu`` parser.
    """
    parser = subparsers.add_parser("export-fmu", help=__doc__.splitlines()[0],
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("model", choices=tuple(OPTIONS), metavar="MODEL",
                        help="braking or whipple")
    parser.add_argument("-o", "--output", required=True, metavar="FILE",
                        help="the FMU to write (e.g. plant.fmu)")
    parser.add_argument("--fmi", type=int, choices=(3, 2), default=3,
                        help="FMI version: 3 (default) or 2")
    parser.add_argument("--speed", type=float, metavar="KMH|M/S",
                        help="start speed: braking km/h (default 20), whipple m/s (default 5)")
    group = parser.add_argument_group("braking")
    group.add_argument("--rider", metavar="NAME|FILE",
                       help="shipped rider (test_rider, male_p5 ... female_p95) or a TOML file "
                            "(default test_rider)")
    group.add_argument("--frame", metavar="FILE", help="frame TOML (like data/frame_61.toml)")
    group.add_argument("--grip", metavar="GRIP",
                       help="road grip: good (default), normal, bad or worst")
    group.add_argument("--road", metavar="FILE|bump:HEIGHT,LENGTH,POSITION",
                       help="road height profile [m] (default: flat)")
    group.add_argument("--sensors", metavar="FILE",
                       help="instrument settings' start values, TOML [sensors] table "
                            "(default: SensorSpec's, no sample-and-hold, no noise)")
    group = parser.add_argument_group("whipple")
    group.add_argument("--params", metavar="FILE",
                       help="parameter file: .toml, .yaml/.yml or a BicycleParameters "
                            "<Bike>Benchmark.txt (default: the Meijaard 2007 benchmark)")
    group.add_argument("--rear-crown", type=float, metavar="M",
                       help="rear tyre crown radius [m]; overrides the file's rcR")
    group.add_argument("--front-crown", type=float, metavar="M",
                       help="front tyre crown radius [m]; overrides the file's rcF")
    parser.set_defaults(func=run)
    return parser


def run(args) -> int:
    """Run ``bikemodels export-fmu`` on parsed arguments: the braking plant or the Whipple bicycle written as an FMI 3.0 or 2.0 co-simulation FMU.

    Parameters
    ----------
    args : argparse.Namespace
        The options of the ``export-fmu`` parser (see the CLI reference).

    Returns
    -------
    int
        The exit code: 0.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Bad input, naming the option or the file and line; nothing is left half-written (``bikemodels.cli.main`` prints it as one line, exit 2).
    """
    from . import export

    for model, options in OPTIONS.items():
        for flag, attribute in options:
            if model != args.model and getattr(args, attribute) is not None:
                raise BikemodelsError(f"{flag} does not apply to the {args.model} model "
                                      f"({model} only)")
    try:  # before any computing
        export.check_target(args.output)
    except ParameterError as exc:
        raise ParameterError("-o", str(exc).split(": ", 1)[1]) from None
    path = _braking(args) if args.model == "braking" else _whipple(args)
    sys.stdout.write(f"{path}: FMI {args.fmi}.0 co-simulation FMU ({args.model})\n")
    return 0


def _braking(args):
    from ..braking.cli import _rider
    from ..braking.model import BrakingModel
    from ..braking.parameters import assemble, load_frame
    from ..braking.road import road_input
    from ..braking.sensors import load_sensor_spec

    speed = 20.0 if args.speed is None else args.speed
    if not (math.isfinite(speed) and 0 < speed <= MAX_BRAKING_SPEED):
        raise ParameterError("--speed", f"must lie in (0, {MAX_BRAKING_SPEED:g}] km/h, "
                                        f"got {speed}")
    road = road_input(args.road) if args.road else None
    sensors = load_sensor_spec(args.sensors) if args.sensors else None
    rider = _rider(args.rider or "test_rider")
    frame = load_frame(args.frame) if args.frame else None
    params = assemble(rider, frame=frame, grip=args.grip or "good",
                      fit_frame_size=frame is None)
    return BrakingModel(params, road=road).export_fmu(args.output, args.fmi, speed=speed / 3.6,
                                                      sensors=sensors)


def _whipple(args):
    from ..whipple.cli import base_parameters, with_crown
    from ..whipple.model import Whipple

    speed = 5.0 if args.speed is None else args.speed
    if not (math.isfinite(speed) and abs(speed) <= MAX_WHIPPLE_SPEED):
        raise ParameterError("--speed", f"must lie within +/-{MAX_WHIPPLE_SPEED:g} m/s, "
                                        f"got {speed}")
    params = base_parameters(argparse.Namespace(params=args.params, strict_inertia=False))
    for option, name, value in (("--rear-crown", "rcR", args.rear_crown),
                                ("--front-crown", "rcF", args.front_crown)):
        if value is not None:
            params = with_crown(params, option, name, value)
    return Whipple(params).export_fmu(args.output, args.fmi, speed=speed)
