"""Braking model: an in-plane front-suspension e-bike with a passive rider.

After Maier, Gyorfi, Wrede, Kasper (2017), Multibody System Dynamics. The
mechanics are generated from ``codegen/braking_ebike.py``; this package
holds the parameters (frames, riders), the manoeuvre and its outputs.

    >>> from bikemodels import braking
    >>> model = braking.BrakingModel.for_rider("test_rider", grip="good")
    >>> eq = model.static_equilibrium()
    >>> res = braking.run(model, braking.Manoeuvre(20 / 3.6, braking.trapezoid(700e5, 100e5, 1.0)))
    >>> res.events["rear_liftoff"], res.signals.head()
"""
from .inputs import PressureSeries, parse_trapezoid, pressure_input, read_pressure_csv, trapezoid
from .manoeuvre import BrakingResult, Manoeuvre, run
from .model import BrakingModel, Equilibrium
from .parameters import (BrakingParameters, Frame, assemble, load_frame, load_passive_rider,
                         solve_posture)
from .plant import BrakingPlant
from .riders import Rider, load_rider, load_riders, rider, rider_names
from .road import RoadProfile, bump, read_road_csv, road_input
from .signals import DESCRIPTIONS, UNITS

__all__ = [
    "BrakingModel", "BrakingParameters", "BrakingPlant", "BrakingResult", "DESCRIPTIONS", "Equilibrium", "Frame",
    "Manoeuvre", "PressureSeries", "Rider", "UNITS", "assemble", "load_frame",
    "load_passive_rider", "load_rider", "load_riders", "parse_trapezoid", "pressure_input",
    "read_pressure_csv", "rider", "rider_names", "run", "solve_posture", "trapezoid",
    "RoadProfile", "bump", "read_road_csv", "road_input",
]
