"""Braking model: an in-plane front-suspension e-bike with a passive rider.

After Maier, Gyorfi, Wrede, Kasper (2017), Multibody System Dynamics. The
mechanics are generated from ``codegen/braking_ebike.py``; this package
holds the parameters (frames, riders), the manoeuvre and its outputs.

    >>> from bikemodels import braking
    >>> model = braking.BrakingModel.for_rider("test_rider", grip="good")
    >>> eq = model.static_equilibrium()
    >>> res = braking.run(model, braking.Manoeuvre(20 / 3.6, braking.trapezoid(700e5, 100e5, 1.0)))
    >>> res.events["rear_liftoff"], res.signals.head()
    >>> braking.study("all", "all", [20], "trapezoid:300..1500/13,100,1.0").frame  # one row per run
"""
from .._lazy import lazy_names

__all__ = [
    "BrakingModel", "BrakingParameters", "BrakingPlant", "BrakingResult", "DESCRIPTIONS", "Equilibrium", "Frame",
    "Manoeuvre", "PressureSeries", "Rider", "UNITS", "assemble", "load_brake", "load_frame",
    "load_passive_rider", "load_rider", "load_riders", "parse_trapezoid", "pressure_input",
    "read_pressure_csv", "rider", "rider_names", "run", "solve_posture", "trapezoid",
    "RoadProfile", "bump", "read_road_csv", "road_input", "SensorSpec", "sensor_readings",
    "Calibration", "Measurement", "calibrate", "read_measurement_csv",
    "StudyResult", "study",
]
# (the calibration's module is .calibration: a submodule named calibrate would,
# once imported, hide the function calibrate behind it)
# imported on first use: the command line reads its options from
# bikemodels.braking.cli without loading scipy, pandas or the compiled model
# (see bikemodels._lazy)
__getattr__, __dir__ = lazy_names(__name__, {
    ".calibration": ["Calibration", "calibrate"],
    ".inputs": ["PressureSeries", "parse_trapezoid", "pressure_input", "read_pressure_csv",
                "trapezoid"],
    ".manoeuvre": ["BrakingResult", "Manoeuvre", "run"],
    ".measurement": ["Measurement", "read_measurement_csv"],
    ".model": ["BrakingModel", "Equilibrium"],
    ".plant": ["BrakingPlant"],
    ".parameters": ["BrakingParameters", "Frame", "assemble", "load_brake", "load_frame",
                    "load_passive_rider", "solve_posture"],
    ".riders": ["Rider", "load_rider", "load_riders", "rider", "rider_names"],
    ".road": ["RoadProfile", "bump", "read_road_csv", "road_input"],
    ".sensors": ["SensorSpec", "sensor_readings"],
    ".signals": ["DESCRIPTIONS", "UNITS"],
    ".studies": ["StudyResult", "study"],
})
