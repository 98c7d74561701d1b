"""What an FMU of a fixed-step plant carries: the model, its start, its variables.

A ``PlantExport`` is built by a model's exporter (``braking.py``,
``whipple.py``) from a running plant, and written by ``export.py`` into
``modelDescription.xml`` (``description.py``) and ``resources/plant.txt``
(``resources.py``), which the C wrapper reads (c/fmu_plant.h). Both take the
variables from ``variables()``, whose order is the value references of
fmu_plant.h: time, the inputs, the outputs, the parameters, the step controls.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# Output term sources besides the model's generated functions (fmu_plant.c).
STATE_SOURCES = ("q", "u", "x", "lam")


@dataclass(frozen=True)
class Output:
    """scale * (sum of sign * source[index]) [, at least lower]: source is "q", "u",
    "x", "lam" (full coordinates, speeds, first-order states, constraint
    multipliers) or a generated function of the model; scale is the value of
    the parameter ``scale_parameter``, or 1."""

    name: str
    unit: str
    description: str
    terms: tuple  # ((source, index, sign), ...), sign +1 or -1
    scale_parameter: str | None = None
    lower: float | None = None


@dataclass(frozen=True)
class Sensors:
    """The instruments of the plant (c/fmu_plant.c reads them through
    _native/bm_sensors.c): where their row comes from, their readings (name,
    unit, description, in bm_sensors.h's order) and their settings (name,
    type, unit, description, start value, least value, greatest value),
    in fmu_plant.h's order."""

    function: str  # the generated sensor output
    slots: tuple  # row_x, row_z, bias_x, bias_z: its entries (a row: one per speed)
    coordinates: tuple  # pitch, theta_F, theta_R: q and u entries
    pressure_inputs: tuple  # front, rear: r entries
    parameters: tuple  # g, slope, R0: parameter indices
    readings: tuple  # ((name, unit, description), ...)
    settings: tuple  # ((name, type, unit, description, start, min, max), ...)


@dataclass(frozen=True)
class Variable:
    """One FMU variable, as modelDescription.xml declares it."""

    name: str
    value_reference: int
    kind: str  # time, input, output, parameter, control
    type: str  # Float64 or Int32
    unit: str  # the manifest's unit ("-" or "": none)
    description: str
    variability: str = "continuous"  # or fixed, tunable
    start: float | int | None = None
    min: float | None = None
    max: float | None = None


@dataclass
class PlantExport:
    """One plant, its start state solved and its variables chosen."""

    manifest: dict  # the generated model's
    title: str  # the FMU's modelName
    description: str
    p: np.ndarray  # parameters, the manifest's order
    structural: list  # per parameter: the start state depends on it (fixed at export)
    y0: np.ndarray  # reduced start state
    q0: np.ndarray  # full start coordinates (the projection's warm start)
    input_min: np.ndarray
    input_max: np.ndarray
    atol_divisor: np.ndarray  # per reduced state: its absolute tolerance is atol / this
    atol_description: str
    outputs: list
    controls: dict  # rtol, atol, substeps, max_substeps, jacobian_reuse
    tables: list = field(default_factory=list)  # (knots, values, slopes) or None, per table
    sensors: Sensors | None = None  # the instruments, if the plant has them
    projection_tolerance: float = 1e-13
    stop_time: float = 1.0
    step_size: float = 1e-3

    @property
    def model(self) -> str:
        """The generated model's name (``braking_ebike``, ``whipple_toroidal``)."""
        return self.manifest["model"]

    def variables(self) -> list:
        """Every FMU variable, in the order of their value references
        (fmu_plant.h): time, the inputs, the outputs (the instruments'
        readings last), the parameters (structural ones fixed, the others
        tunable), the step controls, the instruments' settings.

        Returns
        -------
        list of Variable
            Units are the manifest's (SI).
        """
        man = self.manifest
        out = [Variable("time", 0, "time", "Float64", "s", "simulation time")]
        for j, item in enumerate(man["inputs"]):
            out.append(Variable(item["name"], len(out), "input", "Float64", item["unit"],
                                item["meaning"], start=0.0,
                                min=_bound(self.input_min[j]), max=_bound(self.input_max[j])))
        for o in self.outputs:
            out.append(Variable(o.name, len(out), "output", "Float64", o.unit, o.description))
        for name, unit, description in (self.sensors.readings if self.sensors else ()):
            out.append(Variable(name, len(out), "output", "Float64", unit, description))
        for k, item in enumerate(man["parameters"]):
            structural = self.structural[k]
            note = ("structural: the start state was solved for this value, fixed at export"
                    if structural else "tunable: the start state does not depend on it")
            out.append(Variable(item["name"], len(out), "parameter", "Float64", item["unit"],
                                f"{item['meaning']} ({note})",
                                "fixed" if structural else "tunable", float(self.p[k])))
        c = self.controls
        for name, kind, unit, text, low in CONTROLS:
            description = self.atol_description if name == "atol" else text
            out.append(Variable(name, len(out), "control", kind, unit, description, "fixed",
                                c[name], min=low, max=MAX_SUBSTEPS if kind == "Int32" else None))
        for name, kind, unit, text, start, low, high in (self.sensors.settings
                                                         if self.sensors else ()):
            out.append(Variable(name, len(out), "parameter", kind, unit, text, "fixed", start,
                                min=low, max=high))
        return out


def _bound(value):
    return None if math.isinf(value) else float(value)


MAX_SUBSTEPS = 1_000_000  # as Plant's constructor and fmu_plant.c
# The step controls of the plant (Plant, BrakingPlant): name, type, unit, description, least.
CONTROLS = (
    ("rtol", "Float64", "-", "relative tolerance of each substep's error estimate "
                             "(0: no error control, a fixed cost per step)", 0.0),
    ("atol", "Float64", "-", "", None),
    ("substeps", "Int32", "", "ROS2 substeps per communication step", 1),
    ("max_substeps", "Int32", "", "most substeps per communication step when the error "
                                  "control halves them", 1),
    ("jacobian_reuse", "Int32", "", "communication steps one difference Jacobian may serve "
                                    "(under error control)", 1),
)
