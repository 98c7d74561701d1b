"""The braking plant as an FMU: ``BrakingModel.export_fmu`` delegates here.

The FMU starts where ``BrakingModel.plant(speed)`` starts (steady rolling
from the static equilibrium, solved here with scipy), steps as
``BrakingPlant.step`` (the same C, the same step control) and gives the
outputs of ``BrakingPlant.outputs()`` (the same formulas, evaluated in C),
the instruments' readings of ``plant(speed, sensors=...)`` included (the
same C, _native/bm_sensors.c), their settings parameters fixed after
initialization.
"""
from __future__ import annotations

import math
from dataclasses import fields

import numpy as np

from ..braking.inputs import MAX_PRESSURE
from ..braking.model import BrakingModel
from ..braking.plant import JACOBIAN_REUSE
from ..braking.sensors import SETTINGS, SensorSpec
from ..braking.sensors import DESCRIPTIONS as SENSOR_DESCRIPTIONS
from ..braking.sensors import UNITS as SENSOR_UNITS
from ..braking.signals import DESCRIPTIONS, UNITS
from ..braking.tolerances import SPEED_TIME
from ..errors import BikemodelsError, ParameterError
from . import export, structural
from .plant import Output, PlantExport, Sensors

DEFAULT_SPEED = 20 / 3.6  # m/s
STOP_TIME = 3.0  # s, the FMU's default experiment: a stop from 20 km/h


def _outputs(model: BrakingModel) -> list:
    """BrakingPlant._output_rows as output maps (the names, order and formulas)."""
    i = model.index
    tyres = "tyres"  # per tyre (rear, front): Fz, Fx, kappa, radial deflection, ...

    def out(name, *terms, scale=None, lower=None):
        return Output(name, UNITS[name], DESCRIPTIONS[name], tuple(terms), scale, lower)

    return [
        out("vehicle_speed", ("u", i("x"), 1)),
        out("front_wheel_speed", ("u", i("pitch"), 1), ("u", i("theta_F"), 1), scale="R0"),
        out("rear_wheel_speed", ("u", i("pitch"), 1), ("u", i("theta_R"), 1), scale="R0"),
        out("pitch", ("q", i("pitch"), 1)),
        out("pitch_rate", ("u", i("pitch"), 1)),
        out("fork_deflection", ("q", i("fork"), 1)),
        out("rear_lift_height", (tyres, 3, -1), lower=0.0),
        out("front_load", (tyres, 7, 1)),
        out("rear_load", (tyres, 0, 1)),
    ]


#: The largest seed an FMU's Int32 parameter holds.
MAX_FMU_SEED = 2**31 - 1
# The sensor settings in c/fmu_plant.h's order: the Float64 ones, then the Int32.
_FLOAT_SETTINGS = ("speed_timeout", "timer_resolution", "pressure_low", "pressure_high",
                   "pressure_resolution", "sample_rate", "accel_noise", "gyro_noise",
                   "pressure_noise")
# least and greatest values an importer is told (the C refuses the rest, e.g. a 0 time-out)
_SETTING_BOUNDS = {"sample_rate": (0.0, 1e6), "accel_noise": (0.0, None),
                   "gyro_noise": (0.0, None), "pressure_noise": (0.0, None),
                   "teeth": (1, 10_000), "seed": (0, MAX_FMU_SEED)}


def _sensors(model: BrakingModel, spec: SensorSpec) -> Sensors:
    """The instruments of ``plant(speed, sensors=spec)`` as the C wrapper reads them."""
    if not isinstance(spec, SensorSpec):
        raise ParameterError("sensors", f"must be a SensorSpec, got {type(spec).__name__}")
    if spec.seed > MAX_FMU_SEED:
        raise ParameterError("sensors", f"seed = {spec.seed}: an FMU's seed is an Int32 "
                                        f"parameter, at most {MAX_FMU_SEED}")
    man = model.native.manifest
    slots = model.native.output_slots("sensor")
    names = model.coordinate_names
    for axis in "xz":  # a row: one slot per speed, in order
        row = [slots[f"row_{axis}_{c}"] for c in names]
        if row != list(range(row[0], row[0] + len(names))):
            raise BikemodelsError(f"FMU export: the sensor output's {axis} row is not "
                                  "contiguous")
    parameters = [item["name"] for item in man["parameters"]]
    inputs = [item["name"] for item in man["inputs"]]
    low, high = spec.pressure_range
    start = {**{f.name: getattr(spec, f.name) for f in fields(spec)},
             "pressure_low": low, "pressure_high": high, "sample_rate": spec.sample_rate or 0.0}

    def setting(name, kind):
        unit, text = SETTINGS[name]
        low, high = _SETTING_BOUNDS.get(name, (None, None))
        value = float(start[name]) if kind == "Float64" else int(start[name])
        note = "sensor setting, fixed after initialization (the instruments remember the run)"
        return name, kind, unit, f"{text} ({note})", value, low, high

    return Sensors(
        function="sensor",
        slots=(slots[f"row_x_{names[0]}"], slots[f"row_z_{names[0]}"], slots["bias_x"],
               slots["bias_z"]),
        coordinates=tuple(model.index(name) for name in ("pitch", "theta_F", "theta_R")),
        pressure_inputs=(inputs.index("p_front"), inputs.index("p_rear")),
        parameters=tuple(parameters.index(name) for name in ("g", "slope", "R0")),
        readings=tuple((name, SENSOR_UNITS[name], SENSOR_DESCRIPTIONS[name])
                       for name in SENSOR_UNITS),
        settings=(*(setting(name, "Float64") for name in _FLOAT_SETTINGS),
                  setting("teeth", "Int32"), setting("seed", "Int32")))


def export_braking(model: BrakingModel, path, fmi_version=3, *, speed=DEFAULT_SPEED,
                   substeps=1, rtol=1e-3, atol=1e-6, max_substeps=None,
                   jacobian_reuse=JACOBIAN_REUSE, sensors=None):
    """Write the FMU of ``model.plant(speed, ..., sensors=sensors)`` to ``path``
    (``sensors``: a SensorSpec, the start values of the FMU's sensor settings;
    default SensorSpec()); returns the path.

    Parameters
    ----------
    model : BrakingModel
        The model to export; its start state (static equilibrium and steady
        rolling) is solved here.
    path : str or os.PathLike
        The FMU file, written whole or not at all.
    fmi_version : {3, 2}, optional
        The FMI version of the co-simulation FMU.
    speed : float, optional
        Speed at the start [m/s] (default 20 km/h).
    substeps : int, optional
        ROS2 substeps per communication step.
    rtol, atol : float, optional
        Tolerances of the step control (``rtol=0``: none).
    max_substeps : int, optional
        Most substeps per communication step (default 16 x ``substeps``).
    jacobian_reuse : int, optional
        Communication steps one difference Jacobian may serve.
    sensors : SensorSpec, optional
        The start values of the FMU's sensor settings.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``fmi_version``, ``path``, ``sensors`` (not a SensorSpec, or a
        seed beyond an Int32) or a plant setting out of range.
    ~bikemodels.errors.BikemodelsError
        If the FMU binary is not built or the plant cannot start.
    """
    target = export.prepare(model.native.manifest["model"], path, fmi_version)
    instruments = _sensors(model, SensorSpec() if sensors is None else sensors)
    plant = model.plant(speed, substeps=substeps, rtol=rtol, atol=atol,
                        max_substeps=max_substeps, jacobian_reuse=jacobian_reuse).native_plant
    y0, q0, r0 = plant.y, plant.q, np.zeros(3)
    nq, nu = len(model.ind_q), len(model.ind_u)
    divisor = np.ones(len(y0))
    divisor[nq:nq + nu] = SPEED_TIME  # absolute_tolerances: speeds atol / SPEED_TIME
    manifest = model.native.manifest
    spec = PlantExport(
        manifest=manifest,
        title="bikemodels braking e-bike",
        description=(f"{manifest['description']}; starts rolling steadily at {speed:g} m/s "
                     f"({speed * 3.6:g} km/h), brakes released"),
        p=np.array(model.p), structural=structural.structural_parameters(
            model.native, y0, q0, model.p, r0),
        y0=y0, q0=q0,
        input_min=np.array([0.0, 0.0, -math.inf]),
        input_max=np.array([MAX_PRESSURE, MAX_PRESSURE, math.inf]),
        atol_divisor=divisor,
        atol_description=(f"absolute tolerance of each substep's error estimate: coordinates "
                          f"[m, rad] and tyre slips; speeds atol / {SPEED_TIME:g} s"),
        outputs=_outputs(model),
        controls={"rtol": float(rtol), "atol": float(atol), "substeps": int(substeps),
                  "max_substeps": plant.max_substeps, "jacobian_reuse": int(jacobian_reuse)},
        tables=[None if model.road is None else model.road.table()],
        sensors=instruments,
        stop_time=STOP_TIME)
    return export.write_fmu(spec, target, fmi_version)
