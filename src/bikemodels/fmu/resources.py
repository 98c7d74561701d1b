"""resources/plant.txt: the export as the C wrapper reads it at instantiation.

Whitespace-separated tokens in a fixed order (read_export in c/fmu_plant.c):

    bikemodels-fmu-plant 2
    token TOKEN                      (the FMU's instantiation token / GUID)
    model NAME SOURCE_HASH           (the generated model the binary is built for)
    sizes n n_r n_p n_x n_tables ny n_out n_readings
    names NAME ...                   (every variable, by value reference)
    parameters P ...                 (n_p)
    structural 0|1 ...               (n_p: 1 = fixed at export)
    inputs R ...                     (n_r start values)
    input_min R ...  input_max R ...
    state Y ...                      (ny: the reduced start state)
    coordinates Q ...                (n: its full coordinates)
    atol_divisor D ...               (ny)
    projection_tolerance TOL
    controls RTOL ATOL SUBSTEPS MAX_SUBSTEPS JACOBIAN_REUSE
    table K N S... F... DF...        (per table: N knots, values, slopes)
    output SCALE_PARAMETER LOWER N_TERMS (SOURCE INDEX SIGN)...   (per output)
    sensors FUNCTION ROW_X ROW_Z BIAS_X BIAS_Z PITCH THETA_F THETA_R P_FRONT P_REAR
            G SLOPE R0 TEETH SEED R...     (with instruments, n_readings > 0: the
                                            source of their row, then their settings)
    end

Real numbers are the 16 hex digits of their IEEE 754 bits: exact, and read
the same in any locale. SCALE_PARAMETER is a parameter index or -1, LOWER
NaN for none, SOURCE q, u, x, lam or a generated function's name.
"""
from __future__ import annotations

import math
import struct

import numpy as np

from ..errors import BikemodelsError
from .plant import PlantExport


def bits(value: float) -> str:
    """A real number as the 16 hex digits of its IEEE 754 bits (big-endian).

    Parameters
    ----------
    value : float

    Returns
    -------
    str
        Exact, and read the same in any locale.
    """
    return struct.pack(">d", float(value)).hex()


def _line(keyword, values) -> str:
    return " ".join([keyword, *(bits(v) for v in values)])


def plant_text(export: PlantExport, token: str) -> str:
    """The text of ``resources/plant.txt`` (the format: see the module).

    Parameters
    ----------
    export : PlantExport
        What the FMU is built from.
    token : str
        The FMU's instantiation token (GUID).

    Returns
    -------
    str

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If a variable name is not an identifier or two are the same.
    """
    man = export.manifest
    sizes = man["sizes"]
    names = [item["name"] for item in man["parameters"]]
    variables = export.variables()
    for v in variables:  # one token each, and unique: the C finds them by position
        if not v.name.isidentifier():
            raise BikemodelsError(f"FMU export: the variable name {v.name!r} is not an "
                                  "identifier")
    if len({v.name for v in variables}) != len(variables):
        raise BikemodelsError("FMU export: two variables have the same name")
    c = export.controls
    lines = [
        "bikemodels-fmu-plant 2",
        f"token {token}",
        f"model {man['model']} {man['source_hash']}",
        "sizes " + " ".join(str(v) for v in (
            sizes["n_q"], sizes["n_r"], sizes["n_p"], sizes["n_x"], len(man.get("tables", [])),
            len(export.y0), len(export.outputs),
            len(export.sensors.readings) if export.sensors else 0)),
        "names " + " ".join(v.name for v in variables),
        _line("parameters", export.p),
        "structural " + " ".join("1" if flag else "0" for flag in export.structural),
        _line("inputs", [v.start for v in variables if v.kind == "input"]),
        _line("input_min", export.input_min),
        _line("input_max", export.input_max),
        _line("state", export.y0),
        _line("coordinates", export.q0),
        _line("atol_divisor", export.atol_divisor),
        _line("projection_tolerance", [export.projection_tolerance]),
        f"controls {bits(c['rtol'])} {bits(c['atol'])} {c['substeps']} {c['max_substeps']} "
        f"{c['jacobian_reuse']}",
    ]
    for k in range(len(man.get("tables", []))):
        table = export.tables[k] if k < len(export.tables) else None
        s, f, df = (np.zeros(0),) * 3 if table is None else table
        lines.append(f"table {k} {len(s)} " + " ".join(bits(v) for v in (*s, *f, *df)))
    for o in export.outputs:
        scale = -1 if o.scale_parameter is None else names.index(o.scale_parameter)
        lower = math.nan if o.lower is None else o.lower
        terms = " ".join(f"{source} {index} {sign}" for source, index, sign in o.terms)
        lines.append(f"output {scale} {bits(lower)} {len(o.terms)} {terms}")
    if export.sensors:
        lines.append(_sensor_line(export.sensors))
    lines.append("end")
    return "\n".join(lines) + "\n"


def _sensor_line(sensors) -> str:
    settings = {name: start for name, _, _, _, start, _, _ in sensors.settings}
    integers = (*sensors.slots, *sensors.coordinates, *sensors.pressure_inputs,
                *sensors.parameters, settings["teeth"], settings["seed"])
    reals = [start for name, kind, _, _, start, _, _ in sensors.settings if kind == "Float64"]
    return " ".join(["sensors", sensors.function, *(str(v) for v in integers),
                     *(bits(v) for v in reals)])
