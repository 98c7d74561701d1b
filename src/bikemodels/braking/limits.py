"""Bounds of the braking model's parameters and of its plant's inputs, in one place.

Each range is wide around what a bicycle and a rider can be (SI units): a
value outside it is a typing error or a unit mistake (mm for m, g for kg),
and the model would integrate it anyway into nonsense or a solver failure
that blames the mechanics. Checked when a frame, passive-rider or rider
file is read, when a rider is made, by ``BrakingParameters.with_values``
and at the plant's inputs. The README's braking section has the table.
The pressure inputs' own bounds are in inputs.py (MAX_PRESSURE, MAX_RATE).
"""
from __future__ import annotations

import math
import numbers

from ..errors import ParameterError

#: Fastest start of a braking run or plant [m/s] (72 km/h).
MAX_SPEED = 20.0
#: Largest |drive torque| on the rear wheel [N m] (an e-bike's motor through
#: its lowest gear gives ~250 N m).
MAX_DRIVE_TORQUE = 500.0
#: Shortest and longest call of the fixed-step plant [s]: longer intervals
#: are several steps (or Plant.run). Measured with the default step control
#: (16 substeps at most): 20 ms steps run 100 bar, 50 ms steps fail at once.
MIN_PLANT_STEP = 1e-7
MAX_PLANT_STEP = 0.02

_POINT = (-3.0, 3.0)  # m, a point of the frame relative to the rear hub
_FRAME = {
    **{f"{p}_{c}": _POINT for p in "BCDEFGH" for c in "xz"},
    "pedal_dx": (-0.5, 0.5), "pedal_dz": (-0.5, 0.5),
    "frame_cx": _POINT, "frame_cz": _POINT, "das_x": _POINT, "das_z": _POINT,
    "stanchion_cx": _POINT, "stanchion_cz": _POINT, "dip_c": (-1.0, 1.0),
    "m_frame": (1.0, 100.0), "I_frame": (1e-3, 100.0),
    "m_das": (0.0, 50.0), "I_das": (0.0, 10.0), "m_saddle": (0.0, 20.0),
    "m_stanchion": (0.05, 20.0), "I_stanchion": (1e-5, 10.0), "m_handlebar": (0.0, 10.0),
    "m_dip": (0.05, 20.0), "I_dip": (1e-5, 10.0),
    "m_wheel_R": (0.3, 20.0), "I_wheel_R": (0.005, 5.0),
    "m_wheel_F": (0.3, 20.0), "I_wheel_F": (0.005, 5.0),
    "k_fork": (1e3, 1e6), "c_fork": (0.0, 1e5), "fork_travel": (0.005, 0.3),
    "R0": (0.1, 0.5), "k_tyre": (1e4, 2e6), "c_tyre": (0.0, 1e5),
    "r_brake_F": (0.02, 0.2), "r_brake_R": (0.02, 0.2),
    "frame_size": (0.3, 0.75),
}
_LINEAR = (10.0, 1e8)  # N/m, a rider's translational spring (1e8: a rigid rider)
_ANGULAR = (0.1, 1e6)  # N m/rad, a joint's spring
_DAMPER = (0.0, 1e5)  # N s/m or N m s/rad
_PASSIVE = {
    **{f"k_{j}": _LINEAR for j in ("arm", "leg", "seat", "seat_x")},
    **{f"k_{j}": _ANGULAR for j in ("ankle", "hip", "spine", "neck", "shoulder", "wrist")},
    **{f"c_{j}": _DAMPER for j in ("arm", "leg", "seat", "seat_x", "ankle", "hip", "spine",
                                   "neck", "shoulder", "wrist")},
    "seat_rise": (0.001, 0.3), "seat_travel": (0.001, 0.3),
}
_DEG = math.pi / 180
_RIDER = {
    "stature": (1.0, 2.3), "mass": (30.0, 200.0), "inseam": (0.5, 1.2),
    "frame_size": (0.3, 0.75), "saddle_height": (0.3, 1.2),
    "pelvis_angle": (0.0, 180 * _DEG), "hand_angle": (-180 * _DEG, 180 * _DEG),
    "foot_angle": (-90 * _DEG, 90 * _DEG), "head_angle": (0.0, 180 * _DEG),
    "elbow_flexion": (0.0, 150 * _DEG),
}
_MODEL = {
    "g": (0.1, 30.0), "slope": (-0.35, 0.35),  # rad: 35 %, the steepest paved roads
    "mu_pad": (0.05, 1.5), "A_piston": (1e-5, 1e-2), "v_char": (1e-6, 1.0),
}
_BRAKE = {  # data/brake.toml
    "mu_pad": _MODEL["mu_pad"], "pistons_per_pad": (1.0, 4.0),
    "piston_diameter": (0.005, 0.05),  # m
    "v_char_kmh": (3.6 * _MODEL["v_char"][0], 3.6 * _MODEL["v_char"][1]),  # km/h
}
_CONTACT = {  # data/contact.toml: smoothing lengths and end stops
    "k_stop": (1e3, 1e9), "c_stop": (1.0, 1e6), "e_contact": (1e-7, 1e-2),
    "e_force": (1e-4, 10.0), "v_low": (0.01, 5.0), "v_roll": (1e-3, 5.0),
    "sigma_min": (1e-5, 0.1), "lock_ratio": (1e-4, 0.5),
}
#: (lowest, highest) value of each parameter, by table.
LIMITS = {"frame": _FRAME, "passive_rider": _PASSIVE, "rider": _RIDER, "model": _MODEL,
          "brake": _BRAKE, "contact": _CONTACT}
#: The angles of the rider table, given in degrees in rider files.
ANGLES = {"pelvis_angle", "hand_angle", "foot_angle", "head_angle", "elbow_flexion"}


def limits_of(table: str, name: str):
    """The bounds of one parameter.

    Parameters
    ----------
    table : str
        A key of :data:`LIMITS` (``frame``, ``passive_rider``, ``rider``,
        ``model``, ``brake``, ``contact``).
    name : str
        The parameter.

    Returns
    -------
    tuple of float or None
        (lowest, highest) in SI units (angles in radians), or None if unbounded.
    """
    return LIMITS[table].get(name)


def out_of_range(table: str, name: str, value) -> str | None:
    """Why a value is not a valid parameter.

    Parameters
    ----------
    table : str
        A key of :data:`LIMITS`.
    name : str
        The parameter.
    value : object
        The value (SI units, angles in radians).

    Returns
    -------
    str or None
        The reason (not a real finite number, or outside the limits; angles
        said in degrees), or None if the value is valid.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return f"must be a number, got {value!r}"
    if not math.isfinite(value):
        return f"must be finite, got {value!r}"
    bounds = limits_of(table, name)
    if bounds is None or bounds[0] <= value <= bounds[1]:
        return None
    lo, hi = bounds
    if name in ANGLES:
        return (f"{math.degrees(value):g} degrees is outside [{math.degrees(lo):g}, "
                f"{math.degrees(hi):g}] degrees (braking.limits)")
    return f"{value:g} is outside [{lo:g}, {hi:g}] (SI units, braking.limits)"


def check(table: str, name: str, value) -> float:
    """A parameter value, checked against its limits.

    Parameters
    ----------
    table : str
        A key of :data:`LIMITS`.
    name : str
        The parameter.
    value : object
        The value (SI units).

    Returns
    -------
    float

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the parameter (see :func:`out_of_range`).
    """
    why = out_of_range(table, name, value)
    if why:
        raise ParameterError(name, why)
    return float(value)


def check_inputs(p_front, p_rear, T_drive, what="plant step"):
    """The model's inputs, checked.

    Parameters
    ----------
    p_front, p_rear : float
        Brake line pressures [Pa], in [0, ``inputs.MAX_PRESSURE``].
    T_drive : float
        Drive torque on the rear wheel [N m], |T_drive| <= MAX_DRIVE_TORQUE.
    what : str, optional
        The call, for messages.

    Returns
    -------
    tuple of float
        (p_front, p_rear, T_drive).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the input that is not a finite number or out of range.
    """
    from .inputs import MAX_PRESSURE

    for name, value in (("p_front", p_front), ("p_rear", p_rear)):
        if isinstance(value, numbers.Real) and not isinstance(value, bool) and value < 0:
            raise ParameterError(name, f"{what}: {name} must be non-negative, got {value!r}")
        check_input(name, value, 0.0, MAX_PRESSURE, "Pa")
    check_input("T_drive", T_drive, -MAX_DRIVE_TORQUE, MAX_DRIVE_TORQUE, "N m")
    return float(p_front), float(p_rear), float(T_drive)


def check_input(name: str, value, lo: float, hi: float, unit: str) -> float:
    """A plant input or setting, checked against its range.

    Parameters
    ----------
    name : str
        The input, for messages.
    value : object
        The value.
    lo, hi : float
        Its range, inclusive.
    unit : str
        Its unit, for messages.

    Returns
    -------
    float

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the input that is not a finite number or outside [lo, hi].
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not math.isfinite(value):
        raise ParameterError(name, f"must be a finite number of {unit}, got {value!r}")
    if not lo <= value <= hi:
        raise ParameterError(name, f"{value:g} {unit} is outside [{lo:g}, {hi:g}] {unit} "
                                   "(braking.limits)")
    return float(value)
