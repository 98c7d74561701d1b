"""The braking plant as an FMU: ``BrakingModel.export_fmu`` delegates here.

The FMU starts where ``BrakingModel.plant(speed)`` starts (steady rolling
from the static equilibrium, solved here with scipy), steps as
``BrakingPlant.step`` (the same C, the same step control) and gives the
outputs of ``BrakingPlant.outputs()`` (the same formulas, evaluated in C).
"""
from __future__ import annotations

import math

import numpy as np

from ..braking.inputs import MAX_PRESSURE
from ..braking.model import BrakingModel
from ..braking.plant import JACOBIAN_REUSE
from ..braking.signals import DESCRIPTIONS, UNITS
from ..braking.tolerances import SPEED_TIME
from . import export, structural
from .plant import Output, PlantExport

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


def export_braking(model: BrakingModel, path, fmi_version=3, *, speed=DEFAULT_SPEED,
                   substeps=1, rtol=1e-3, atol=1e-6, max_substeps=None,
                   jacobian_reuse=JACOBIAN_REUSE):
    """Write the FMU of ``model.plant(speed, ...)`` to ``path``; returns the path."""
    target = export.prepare(model.native.manifest["model"], path, fmi_version)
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
        stop_time=STOP_TIME)
    return export.write_fmu(spec, target, fmi_version)
