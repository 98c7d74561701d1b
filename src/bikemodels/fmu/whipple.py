"""The Whipple bicycle as an FMU: ``Whipple.export_fmu`` delegates here.

The FMU starts at ``Whipple.upright_state(speed, ...)``, steps as the native
fixed-step plant (``bike.native.plant``) with the applied roll, steer and
rear-wheel torques held over each step, and gives the reduced state and a
few named outputs.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import BikemodelsError
from . import export, structural
from .plant import Output, PlantExport

DEFAULT_SPEED = 5.0  # m/s: the benchmark is self-stable from 4.3 to 6.0 m/s
STOP_TIME = 5.0  # s


def _outputs(bike) -> list:
    man = bike.native.manifest
    q_names, u_names = bike.coordinate_names, bike.speed_names
    out = []
    for name in bike.state_names:  # the reduced state
        source, items = ("q", man["coordinates"]) if name in q_names else ("u", man["speeds"])
        k = (q_names if source == "q" else u_names).index(name)
        out.append(Output(name, items[k]["unit"], items[k]["meaning"], ((source, k, 1),)))
    pitch, yaw = q_names.index("pitch"), q_names.index("yaw")
    out += [
        Output("pitch", "rad", "rear frame pitch about the rear axle (a dependent coordinate)",
               (("q", pitch, 1),)),
        Output("yaw_rate", "rad/s", "heading rate of the rear frame", (("u", yaw, 1),)),
        # Whipple.contact_forces: the normal multipliers with the sign of a load
        Output("rear_normal_force", "N", "ground's normal force on the rear tyre (positive "
               "pushing up)", (("lam", 0, -1),)),
        Output("front_normal_force", "N", "ground's normal force on the front tyre (positive "
               "pushing up)", (("lam", 1, -1),)),
        Output("front_contact_x", "m", "front contact point, ground x",
               (("contact_points", 3, 1),)),
        Output("front_contact_y", "m", "front contact point, ground y (right)",
               (("contact_points", 4, 1),)),
    ]
    return out


def export_whipple(bike, path, fmi_version=3, *, speed=DEFAULT_SPEED, roll=0.0, steer=0.0,
                   roll_rate=0.0, steer_rate=0.0, substeps=1, rtol=1e-3, atol=1e-6,
                   max_substeps=None, jacobian_reuse=1):
    """Write the FMU of the bicycle started at ``bike.upright_state(speed, ...)``.

    Parameters
    ----------
    bike : Whipple
        The bicycle to export.
    path : str or os.PathLike
        The FMU file, written whole or not at all.
    fmi_version : {3, 2}, optional
        The FMI version of the co-simulation FMU.
    speed : float, optional
        Forward speed at the start [m/s] (default 5).
    roll, steer : float, optional
        Roll and steer angles at the start [rad].
    roll_rate, steer_rate : float, optional
        Their rates [rad/s].
    substeps : int, optional
        ROS2 substeps per communication step.
    rtol, atol : float, optional
        Tolerances of the step control (``rtol=0``: none).
    max_substeps : int, optional
        Most substeps per communication step (default 16 x ``substeps``).
    jacobian_reuse : int, optional
        Communication steps one difference Jacobian may serve.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``fmi_version``, ``path`` or a start value out of range.
    ~bikemodels.errors.BikemodelsError
        If the FMU binary is not built or the plant cannot start.
    """
    target = export.prepare(bike.native.manifest["model"], path, fmi_version)
    q, u = bike.upright_state(speed, roll=roll, steer=steer, roll_rate=roll_rate,
                              steer_rate=steer_rate)
    try:
        plant = bike.native.plant(bike.reduced_state(q, u), bike.p, q_guess=q,
                                  substeps=substeps, rtol=rtol, atol=atol,
                                  max_substeps=max_substeps, jacobian_reuse=jacobian_reuse)
    except (TypeError, ValueError) as exc:
        raise BikemodelsError(f"plant: {exc}") from None
    y0, q0 = plant.y, plant.q
    manifest = bike.native.manifest
    p = bike.parameters
    spec = PlantExport(
        manifest=manifest,
        title="bikemodels Whipple bicycle",
        description=(f"{manifest['description']}, crown radii rear {p.rcR:g} m, front "
                     f"{p.rcF:g} m; starts upright at {speed:g} m/s"),
        p=np.array(bike.p),
        structural=structural.structural_parameters(bike.native, y0, q0, bike.p, np.zeros(3)),
        y0=y0, q0=q0,
        input_min=np.full(3, -math.inf), input_max=np.full(3, math.inf),
        atol_divisor=np.ones(len(y0)),
        atol_description="absolute tolerance of each substep's error estimate, every state",
        outputs=_outputs(bike),
        controls={"rtol": float(rtol), "atol": float(atol), "substeps": int(substeps),
                  "max_substeps": plant.max_substeps, "jacobian_reuse": int(jacobian_reuse)},
        stop_time=STOP_TIME)
    return export.write_fmu(spec, target, fmi_version)
