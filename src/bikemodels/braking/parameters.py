"""Parameter sets of the braking model: frame + rider + passive rider + tyre + brake.

:func:`assemble` puts a frame (Maier et al. 2017 Table 2, or a copy of its
file), a rider (riders.py) and the shared passive-rider spring-dampers
together, moves the saddle to the rider's saddle height, and solves the
rider's sitting posture from the two loop closures (hand on the grip, foot
on the pedal): an unreachable grip or pedal is a :class:`ParameterError`.
The springs are relaxed in that posture (rest angles and lengths).
"""
from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from .. import tyre
from ..errors import FileFormatError, ParameterError
from ..files import file_path, read_toml
from . import limits
from .riders import DATA, Rider, rider as shipped_rider

FRAME_KEYS = ["B_x", "B_z", "C_x", "C_z", "D_x", "D_z", "F_x", "F_z", "G_x", "G_z", "H_x",
              "H_z", "pedal_dx", "pedal_dz", "m_frame", "frame_cx", "frame_cz", "I_frame",
              "m_das", "das_x", "das_z", "I_das", "m_saddle", "m_stanchion", "stanchion_cx",
              "stanchion_cz", "I_stanchion", "m_handlebar", "m_dip", "dip_c", "I_dip",
              "m_wheel_R", "I_wheel_R", "m_wheel_F", "I_wheel_F", "k_fork", "c_fork",
              "fork_travel", "R0", "k_tyre", "c_tyre", "r_brake_F", "r_brake_R"]
FRAME_OPTIONAL = {"name", "frame_size", "E_x", "E_z"}
PASSIVE_KEYS = ["k_arm", "c_arm", "k_leg", "c_leg", "k_ankle", "c_ankle", "k_hip", "c_hip",
                "k_spine", "c_spine", "k_neck", "c_neck", "k_shoulder", "c_shoulder", "k_wrist",
                "c_wrist", "k_seat", "c_seat", "seat_rise", "seat_travel", "k_seat_x", "c_seat_x"]
# Must be >= 0; everything else in FRAME_KEYS / PASSIVE_KEYS that is a mass,
# stiffness, inertia or length must be > 0.
_MAY_BE_ZERO = {"pedal_dx", "pedal_dz", "c_fork", "c_tyre", "I_das", "m_saddle", "m_das",
                "m_handlebar", "c_arm", "c_leg", "c_seat", "c_seat_x"} | {
    f"c_{j}" for j in ("ankle", "hip", "spine", "neck", "shoulder", "wrist")}
_SIGNED = {"B_x", "B_z", "C_x", "C_z", "D_x", "D_z", "F_x", "F_z", "G_x", "G_z", "H_x", "H_z",
           "pedal_dx", "pedal_dz", "frame_cx", "frame_cz", "das_x", "das_z", "stanchion_cx",
           "stanchion_cz", "dip_c", "E_x", "E_z"}

# Brake hardware (data/brake.toml) and the numerical smoothing and stops
# (data/contact.toml): assumptions, each value's provenance in its file.
BRAKE_KEYS = ["mu_pad", "pistons_per_pad", "piston_diameter", "v_char_kmh"]
CONTACT_KEYS = ["k_stop", "c_stop", "e_contact", "e_force", "v_low", "v_roll", "sigma_min",
                "lock_ratio"]
GRIP_NAMES = tuple(tyre.GRIPS)


def _read_toml(path, table):
    path = file_path(path)
    try:
        stamp = os.stat(path)
    except OSError:
        data = read_toml(path)  # its named error
    else:
        data = _parsed_toml(path, stamp.st_mtime_ns, stamp.st_size)
    if table not in data or not isinstance(data[table], dict):
        raise FileFormatError(path, None, f"expected a [{table}] table")
    return path, dict(data[table])


@lru_cache(maxsize=64)
def _parsed_toml(path, mtime_ns, size):
    """read_toml(path), once for each version of the file (its stamp): every
    model built (one per sampled rider in a study) read the same shipped
    files again, half of assemble's time."""
    return read_toml(path)


def _line_of(path, key):
    for number, line in enumerate(Path(path).read_text().splitlines(), 1):
        if line.split("=")[0].strip() == key:
            return number
    return None


def _numbers(path, values, keys, optional, table):
    unknown = set(values) - set(keys) - optional
    if unknown:
        key = sorted(unknown)[0]
        raise FileFormatError(path, _line_of(path, key), f"unknown key; known: "
                              f"{', '.join(keys)}", key=key)
    missing = [k for k in keys if k not in values]
    if missing:
        raise FileFormatError(path, None, f"missing keys {missing}")
    out = {}
    for key in keys:
        value = values[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise FileFormatError(path, _line_of(path, key), "must be a finite number", key=key)
        value = float(value)
        if key not in _SIGNED and (value < 0 or (value == 0 and key not in _MAY_BE_ZERO)):
            raise FileFormatError(path, _line_of(path, key),
                                  "must be positive" if key not in _MAY_BE_ZERO
                                  else "must not be negative", key=key)
        why = limits.out_of_range(table, key, value)
        if why:
            raise FileFormatError(path, _line_of(path, key), why, key=key)
        out[key] = value
    for key in sorted(optional - {"name"}):  # checked; E_x, E_z are not used
        if key in values:
            why = limits.out_of_range(table, key, values[key])
            if why:
                raise FileFormatError(path, _line_of(path, key), why, key=key)
    if "name" in values and not isinstance(values["name"], str):
        raise FileFormatError(path, _line_of(path, "name"), "must be a string", key="name")
    return out


@dataclass(frozen=True)
class Frame:
    """A hardtail frame: its geometry, masses, fork and tyres.

    Parameters
    ----------
    name : str
        A label.
    frame_size : float
        Seat-tube length [m].
    values : dict
        The model's frame parameters by name (points relative to the rear hub
        [m], masses [kg], inertias [kg m^2], stiffnesses and damping in SI).
    """
    name: str
    frame_size: float
    values: dict

    def scaled_to(self, size: float) -> "Frame":
        """This frame's design at another size (ASSUMPTION, no data for other sizes).

        The head tube top D and the grip H move by half the size change along the
        steer axis and the grip also by 0.4 x the change in x (shorter reach);
        hubs, crank bearing and masses stay. The saddle follows the rider
        (:func:`assemble`).

        Parameters
        ----------
        size : float
            The new seat-tube length [m].

        Returns
        -------
        Frame

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``frame_size`` if ``size`` is outside its limits.
        """
        size = limits.check("frame", "frame_size", size)
        d = dict(self.values)
        delta = size - self.frame_size
        axis = np.array([d["D_x"] - d["C_x"], d["D_z"] - d["C_z"]])
        axis /= np.linalg.norm(axis)
        for px, pz in (("D_x", "D_z"), ("H_x", "H_z")):
            d[px] += 0.5 * delta * axis[0]
            d[pz] += 0.5 * delta * axis[1]
        d["H_x"] += 0.4 * delta
        return Frame(f"{self.name} scaled to {size * 100:.0f} cm", size, d)


def load_frame(path=DATA / "frame_61.toml") -> Frame:
    """A hardtail frame from a TOML file laid out like data/frame_61.toml.

    Parameters
    ----------
    path : str or os.PathLike, optional
        The file; default the test bike of Maier et al. (2017), 61 cm.

    Returns
    -------
    Frame

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file, line and key: unreadable, no such table, an unknown
        or missing key, or a value that is not a finite number or is outside
        its limits (:mod:`bikemodels.braking.limits`).
    """
    path, values = _read_toml(path, "frame")
    numbers = _numbers(path, values, FRAME_KEYS, FRAME_OPTIONAL, "frame")
    size = values.get("frame_size", 0.61)
    return Frame(str(values.get("name", path.stem)), float(size), numbers)


def load_passive_rider(path=DATA / "passive_rider.toml") -> dict:
    """The passive rider's spring-dampers from a TOML file laid out like
    data/passive_rider.toml.

    Parameters
    ----------
    path : str or os.PathLike, optional
        The file; default the shipped one.

    Returns
    -------
    dict
        Stiffnesses ``k_*`` (N/m or N m/rad), damping ``c_*`` (N s/m or
        N m s/rad) and the saddle's travel [m], by name.

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file, line and key: unreadable, no such table, an unknown
        or missing key, or a value that is not a finite number or is outside
        its limits (:mod:`bikemodels.braking.limits`).
    """
    path, values = _read_toml(path, "passive_rider")
    return _numbers(path, values, PASSIVE_KEYS, set(), "passive_rider")


def load_brake(path=DATA / "brake.toml") -> dict:
    """The model's brake parameters from a file laid out like data/brake.toml
    (pad friction, pistons, stick-slip speed).

    Parameters
    ----------
    path : str or os.PathLike, optional
        The file; default the shipped one.

    Returns
    -------
    dict
        ``mu_pad`` (dimensionless), ``A_piston`` (piston area per pad [m^2])
        and ``v_char`` (characteristic slip speed of the pad friction [m/s]).

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file, line and key: unreadable, no such table, an unknown
        or missing key, or a value that is not a finite number or is outside
        its limits (:mod:`bikemodels.braking.limits`).
    """
    path, values = _read_toml(path, "brake")
    b = _numbers(path, values, BRAKE_KEYS, set(), "brake")
    return {"mu_pad": b["mu_pad"],
            "A_piston": b["pistons_per_pad"] * math.pi * b["piston_diameter"] ** 2 / 4,
            "v_char": b["v_char_kmh"] / 3.6}


def load_contact(path=DATA / "contact.toml") -> dict:
    """Numerical smoothing lengths and end stops (data/contact.toml).

    Parameters
    ----------
    path : str or os.PathLike, optional
        The file; default the shipped one.

    Returns
    -------
    dict
        The contact parameters by name (SI units).

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file, line and key: unreadable, no such table, an unknown
        or missing key, or a value that is not a finite number or is outside
        its limits (:mod:`bikemodels.braking.limits`).
    """
    path, values = _read_toml(path, "contact")
    return _numbers(path, values, CONTACT_KEYS, set(), "contact")


@dataclass
class Posture:
    """Joint angles [rad] of the relaxed sitting posture and the derived geometry."""

    angles: dict
    arm_length: float  # shoulder-wrist distance
    leg_length: float  # hip-ankle distance
    torso_lean: float  # torso axis from vertical, forward positive [rad]
    saddle: tuple  # G (x, z)


def _two_link(start, end, l1, l2, bend, what):
    """Directions (psi1, psi2) of a two-link chain from start to end; bend +1
    puts the middle joint on the left of start->end (counter-clockwise)."""
    d = np.asarray(end) - np.asarray(start)
    dist = float(np.hypot(*d))
    if dist >= l1 + l2 or dist <= abs(l1 - l2):
        raise ParameterError(what, f"unreachable: the distance {dist:.3f} m lies outside "
                                   f"[{abs(l1 - l2):.3f}, {l1 + l2:.3f}] m")
    base = math.atan2(d[1], d[0])
    alpha = math.acos((l1 ** 2 + dist ** 2 - l2 ** 2) / (2 * l1 * dist))
    psi1 = base + bend * alpha
    mid = np.asarray(start) + l1 * np.array([math.cos(psi1), math.sin(psi1)])
    e = np.asarray(end) - mid
    return psi1, math.atan2(e[1], e[0])


def _dir(a):
    return np.array([math.cos(a), math.sin(a)])


def solve_posture(values: dict, rider: Rider) -> Posture:
    """Joint angles that close both loops (hands on the grips, feet on the
    pedals) for this rider on this frame, its saddle already set.

    Parameters
    ----------
    values : dict
        The assembled parameters so far (frame points, rider segments).
    rider : ~bikemodels.braking.riders.Rider
        The rider (posture choices, elbow flexion).

    Returns
    -------
    Posture
        Joint angles [rad], arm and leg lengths [m], torso lean [rad], saddle.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``saddle_height`` (the pedals are out of reach), ``handlebar``
        (the grips are out of reach, or too close) or ``pedal``.
    """
    v = values
    hip = np.array([v["G_x"] + v["hip_dx"], v["G_z"] + v["hip_dz"]])
    # legs: ankle from the pedal and the fixed foot angle
    psi_f = v["psi_foot"]
    pedal = np.array([v["B_x"] + v["pedal_dx"], v["B_z"] + v["pedal_dz"]])
    normal = np.array([-math.sin(psi_f), math.cos(psi_f)])
    ankle = pedal - v["ball_a"] * _dir(psi_f) - v["ball_n"] * normal
    leg = float(np.hypot(*(ankle - hip)))
    if leg > 0.995 * (v["L_thigh"] + v["L_shank"]):
        raise ParameterError("saddle_height", f"pedal unreachable for {rider.name}: hip to "
                             f"ankle {leg:.3f} m, leg {v['L_thigh'] + v['L_shank']:.3f} m "
                             "(saddle too high for this rider)")
    psi_th, psi_sh = _two_link(hip, ankle, v["L_thigh"], v["L_shank"], +1, "pedal")
    # arms: torso lean such that the elbow is flexed as chosen
    psi_pel = v["psi_pelvis"]
    lumbar = hip + v["L_pelvis"] * _dir(psi_pel)
    wrist = np.array([v["H_x"], v["H_z"]]) - v["L_grip"] * _dir(v["psi_hand"])
    l1, l2 = v["L_upper_arm"], v["L_lower_arm"]
    arm = math.sqrt(l1 ** 2 + l2 ** 2 + 2 * l1 * l2 * math.cos(rider.elbow_flexion))

    def gap(psi):
        return float(np.hypot(*(wrist - lumbar - v["L_torso"] * _dir(psi)))) - arm

    towards = math.atan2(*(wrist - lumbar)[::-1])
    upright = math.radians(150.0)
    if gap(towards) > 0:
        raise ParameterError("handlebar", f"unreachable for {rider.name}: the grip is "
                             f"{gap(towards):.3f} m beyond the arms even leaning onto it")
    if gap(upright) < 0:
        raise ParameterError("handlebar", f"too close for {rider.name}: the arms cannot reach "
                             f"the chosen elbow flexion even sitting upright")
    psi_t = brentq(gap, towards, upright, xtol=1e-14)
    shoulder = lumbar + v["L_torso"] * _dir(psi_t)
    # elbow below the shoulder-wrist line (clockwise side, bend -1)
    psi_ua, psi_fa = _two_link(shoulder, wrist, l1, l2, -1, "handlebar")
    angles = {
        "spine": psi_t - psi_pel, "neck": rider.head_angle - psi_t,
        "shoulder": psi_ua - psi_t, "elbow": psi_fa - psi_ua, "wrist": v["psi_hand"] - psi_fa,
        "hip": psi_th - psi_pel, "knee": psi_sh - psi_th, "ankle": psi_f - psi_sh,
    }
    return Posture(angles, arm, leg, math.pi / 2 - psi_t, (v["G_x"], v["G_z"]))


@dataclass
class BrakingParameters:
    """Every slot of the model's parameter vector, with where it came from."""

    values: dict
    frame: Frame
    rider: Rider
    grip: str
    posture: Posture
    notes: list = field(default_factory=list)

    def to_array(self, names) -> np.ndarray:
        """The parameter vector of the compiled model.

        Parameters
        ----------
        names : sequence of str
            The model's parameter slots, in order.

        Returns
        -------
        numpy.ndarray
            The values (SI units).

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the first slot not set (compiled model and parameters differ:
            rebuild the package).
        """
        missing = [n for n in names if n not in self.values]
        if missing:
            raise ParameterError(missing[0], "not set (compiled model and parameters differ: "
                                             "rebuild the package)")
        return np.array([self.values[n] for n in names], dtype=float)

    def with_posture_values(self, **changes) -> "BrakingParameters":
        """:meth:`with_values`, then the rider's sitting posture solved again
        for the changed geometry (saddle G, grip H, pedal, hip offset, segment
        lengths, the fixed hand, foot and pelvis angles) and the springs
        relaxed in it: the rest angles and lengths follow, as in
        :func:`assemble`.

        Parameters
        ----------
        **changes : float
            New values by parameter name (SI units: m, rad).

        Returns
        -------
        BrakingParameters

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming a derived key (``rest_*``, ``L0_arm``, ``L0_leg``), an unknown
            key or one out of its limits, or an unreachable grip or pedal.
        """
        derived = sorted(k for k in changes if k.startswith("rest_") or k in ("L0_arm", "L0_leg"))
        if derived:
            raise ParameterError(derived[0], "follows from the rider's posture (the springs' "
                                             "rest); change the geometry instead")
        new = self.with_values(**changes)
        posture = solve_posture(new.values, self.rider)
        return BrakingParameters(_relaxed_in(new.values, posture), self.frame, self.rider,
                                 self.grip, posture, list(self.notes))

    def tyre(self, wheel) -> dict:
        """One wheel's Magic Formula slots by TIR key.

        Parameters
        ----------
        wheel : {'front', 'rear'}

        Returns
        -------
        dict
            ``{'PDX1': ..., ...}``, every key of :data:`TYRE_KEYS`.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``wheel`` when it is neither.
        """
        tags = {"front": "F", "rear": "R"}
        if wheel not in tags:
            raise ParameterError("wheel", f"must be 'front' or 'rear', got {wheel!r}")
        return {k: self.values[f"{k}_{tags[wheel]}"] for k in TYRE_KEYS}

    def value(self, name) -> float:
        """The value of slot ``name`` (SI units).

        Parameters
        ----------
        name : str
            A slot, or a tyre key without its wheel's suffix (``LMUX`` for
            ``LMUX_F`` and ``LMUX_R``) when both wheels share its value.

        Returns
        -------
        float

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``name``: unknown, or a tyre key the wheels differ in.
        """
        if name in self.values:
            return self.values[name]
        if name in TYRE_KEYS:
            front, rear = self.values[f"{name}_F"], self.values[f"{name}_R"]
            if front != rear:
                raise ParameterError(name, f"differs between the wheels ({name}_F = {front:g}, "
                                           f"{name}_R = {rear:g}); name {name}_F or {name}_R")
            return front
        raise ParameterError(name, "no such model parameter")

    def with_values(self, **changes) -> "BrakingParameters":
        """A copy with some parameter values changed, each checked against its
        limits; a tyre key without its wheel's suffix (``LMUX=0.5``) changes it
        on both wheels.

        Parameters
        ----------
        **changes : float
            New values by parameter name (SI units).

        Returns
        -------
        BrakingParameters

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming an unknown parameter or a value outside its limits.
        """
        for key in [k for k in changes if k in TYRE_KEYS and k not in self.values]:
            value = changes.pop(key)
            for tag in WHEELS:
                changes.setdefault(f"{key}_{tag}", value)
        for key, value in changes.items():
            if key not in self.values:
                raise ParameterError(key, "no such model parameter")
            table = next((t for t in ("frame", "passive_rider", "model")
                          if limits.limits_of(t, key)), "model")
            limits.check(table, key, value)
        return BrakingParameters(dict(self.values, **{k: float(v) for k, v in changes.items()}),
                                 self.frame, self.rider, self.grip, self.posture, list(self.notes))


#: Each wheel's Magic Formula slots in the compiled model, by TIR key: the
#: slot of key K is K_R on the rear wheel, K_F on the front
#: (codegen/braking_ebike.py TYRE_COEFFICIENTS: one form for MF 5.2 and 6.x).
TYRE_KEYS = ("FNOMIN", "LFZO", "PCX1", "PDX1", "PDX2", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1",
             "PKX2", "PKX3", "PHX1", "PHX2", "PVX1", "PVX2", "PPX1", "PPX2", "PPX3", "PPX4",
             "DPI", "A_MU", "LMUX", "LKX", "LEX", "LCX", "LHX", "LVX", "PTX1", "PTX2", "PTX3",
             "LSGKP", "CX_INV", "PCFX1", "PCFX2", "PCFX3", "QSY1")
WHEELS = {"R": "tyre_rear", "F": "tyre_front"}
# taken from the file as they are (scaling factors default to 1, polynomial
# terms to 0: tyre.magic_formula.longitudinal_coefficients)
_FROM_FILE = ("FNOMIN", "LFZO", "PCX1", "PDX1", "PDX2", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1",
              "PKX2", "PKX3", "PHX1", "PHX2", "PVX1", "PVX2", "LHX", "LVX", "QSY1")


def _file_error(props, key, message):
    entry = props.entry(key) if props is not None else None
    return FileFormatError(props.path, entry.line if entry else None, message, key=key)


def tyre_values(grip="good", tir=None) -> dict:
    """One wheel's Magic Formula slots (:data:`TYRE_KEYS`, unsuffixed) from a tyre.

    MF 5.2 (PAC2002) or MF 6.1/6.2 pure longitudinal slip, at the file's
    inflation pressure (INFLPRES, else NOMPRES). The grip's scaling LMUX, LKX,
    LEX, LCX comes from the file's ``[BIKEMODELS_GRIPS]`` section, else it is
    fitted to the grip's Burckhardt curve; the other scaling factors (LFZO,
    LHX, LVX, LSGKP) are the file's. The compiled tyre has no camber (PDX3
    drops out) and uses QSY1 alone for the rolling resistance.

    Parameters
    ----------
    grip : str, optional
        A road grip of :data:`bikemodels.tyre.GRIPS` (``good``, ...).
    tir : str or os.PathLike, optional
        An MF-Tyre property file; default the shipped 47-622 tyre.

    Returns
    -------
    dict
        TYRE_KEY -> value (SI units: FNOMIN [N], the rest dimensionless or as
        the TIR convention gives them).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``grip`` (unknown).
    ~bikemodels.errors.FileFormatError
        Naming the file and line of a missing, invalid or unsupported
        coefficient, or a file that cannot be read.
    """
    if not isinstance(grip, str) or grip not in tyre.GRIPS:
        raise ParameterError("grip", f"unknown grip {grip!r}; known: {', '.join(tyre.GRIPS)}")
    if tir is None:
        return dict(_shipped_tyre_values(grip))
    return _tyre_values(grip, tyre.read_tir(tir))


@lru_cache(maxsize=None)
def _shipped_tyre_values(grip):
    """The shipped tyre's slots, read and fitted once per grip (a package file)."""
    return _tyre_values(grip, tyre.load_bicycle_tyre())


def _tyre_values(grip, props) -> dict:
    """tyre_values of the read tyre ``props``."""
    mf = tyre.MagicFormula(props)
    c = mf.coefficients
    if mf.version != "5.2" and c["LMUV"] != 0.0:  # (MF 5.2 has no LMUV term)
        raise _file_error(props, "LMUV", "friction that falls with slip speed (LMUV != 0) is "
                                         "not in the braking model's compiled tyre; set it to 0")
    out = {k: float(c[k]) for k in _FROM_FILE}
    zero = dict.fromkeys(("PPX1", "PPX2", "PPX3", "PPX4", "DPI", "PTX1", "PTX2", "PTX3",
                          "CX_INV", "PCFX1", "PCFX2", "PCFX3"), 0.0)
    if mf.version == "5.2":
        # the MF 6 terms drop out: A_MU = 1 makes LMUX' = LMUX
        out.update(zero, A_MU=1.0, LSGKP=float(c["LSGKP"]),
                   **{k: float(c[k]) for k in ("PTX1", "PTX2", "PTX3")})
    else:  # MF 6.x: pressure terms at the file's pressure, relaxation Kxk / Cx
        stiffness = c["LONGITUDINAL_STIFFNESS"]
        if stiffness is not None and not stiffness > 0:
            raise _file_error(props, "LONGITUDINAL_STIFFNESS",
                              "an MF 6 tyre's relaxation length is Kxk / Cx: the longitudinal "
                              "carcass stiffness Cx [N/m] must be positive")
        nominal = c["NOMPRES"]
        pressure = next((c[k] for k in ("INFLPRES", "NOMPRES") if c[k] is not None), None)
        dpi = (pressure - nominal) / nominal if nominal else 0.0  # as MagicFormula
        out.update(zero, A_MU=float(mf.a_mu), LSGKP=1.0, DPI=float(dpi),
                   CX_INV=0.0 if stiffness is None else 1.0 / float(stiffness),
                   **{k: float(c[k]) for k in ("PPX1", "PPX2", "PPX3", "PPX4", "PCFX1",
                                               "PCFX2", "PCFX3")})
    if not (out["PTX1"] * out["LSGKP"] > 0 or out["CX_INV"] > 0):  # sigma(FNOMIN) = 0
        # as tyre.TransientSlip: no relaxation data, the slip follows the
        # kinematic slip (here within the relaxation floor sigma_min)
        warnings.warn(f"{props.path}: no relaxation data (PTX1..3 = 0 or no "
                      "LONGITUDINAL_STIFFNESS): the braking model's transient slip follows "
                      "the kinematic slip within sigma_min", tyre.TyreFileWarning, stacklevel=4)
    scaling = tyre.grip_scaling(mf, grip)
    out.update({k: float(scaling[k]) for k in ("LMUX", "LKX", "LEX", "LCX")})
    return out


def both_tyres(grip="good", tyre_front=None, tyre_rear=None) -> dict:
    """The model's tyre slots of both wheels, each wheel its own file.

    Parameters
    ----------
    grip : str, optional
        A road grip of :data:`bikemodels.tyre.GRIPS`.
    tyre_front, tyre_rear : str or os.PathLike, optional
        MF-Tyre property files; default (None) the shipped 47-622.

    Returns
    -------
    dict
        ``K_F`` from ``tyre_front`` and ``K_R`` from ``tyre_rear`` for every
        key K of :data:`TYRE_KEYS`.

    Raises
    ------
    ~bikemodels.errors.ParameterError, ~bikemodels.errors.FileFormatError
        As for :func:`tyre_values`.
    """
    front = tyre_values(grip, tyre_front)
    rear = front if tyre_rear == tyre_front else tyre_values(grip, tyre_rear)
    out = {f"{k}_F": v for k, v in front.items()}
    out.update({f"{k}_R": v for k, v in rear.items()})
    return out


def assemble(rider: Rider | str = "test_rider", frame: Frame | None = None, grip="good",
             passive: dict | None = None, g=9.81, slope=0.0,
             fit_frame_size=True, brake=None, tyre_front=None,
             tyre_rear=None) -> BrakingParameters:
    """The full parameter set of a rider on a frame on a road grip.

    The frame is scaled to the rider's Table-1 frame size (Maier et al.
    2017), the saddle set to the rider, and the relaxed posture solved
    (:func:`solve_posture`); the tyre radius and vertical stiffness stay the
    frame's (Table 2).

    Parameters
    ----------
    rider : ~bikemodels.braking.riders.Rider or str, optional
        A rider or a shipped rider's name.
    frame : Frame, optional
        Default the test bike (data/frame_61.toml).
    grip : str, optional
        A road grip of :data:`bikemodels.tyre.GRIPS`.
    passive : dict, optional
        The passive rider's spring-dampers, like :func:`load_passive_rider`'s.
    g : float, optional
        Gravitational acceleration [m/s^2].
    slope : float, optional
        Road gradient [rad], positive uphill.
    fit_frame_size : bool, optional
        Scale the frame to the rider (True) or keep it.
    brake : str or os.PathLike, optional
        A brake file like data/brake.toml.
    tyre_front, tyre_rear : str or os.PathLike, optional
        MF-Tyre property files; default the shipped 47-622.

    Returns
    -------
    BrakingParameters

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the argument of the wrong type or out of its limits, a tyre the
        compiled model cannot take, or the posture that cannot be reached.
    ~bikemodels.errors.FileFormatError
        For a file that cannot be read.
    """
    if isinstance(rider, str):
        rider = shipped_rider(rider)
    if not isinstance(rider, Rider):
        raise ParameterError("rider", f"must be a Rider or a shipped rider's name, got "
                                      f"{rider!r}")
    if frame is not None and not isinstance(frame, Frame):
        raise ParameterError("frame", f"must be a Frame (load_frame(path)) or None, got "
                                      f"{frame!r}")
    if passive is not None and not isinstance(passive, dict):
        raise ParameterError("passive", f"must be a dict of the passive rider's values "
                                        f"(load_passive_rider()) or None, got {passive!r}")
    if passive is not None:
        missing = [k for k in PASSIVE_KEYS if k not in passive]
        if missing:
            raise ParameterError("passive", f"missing {missing}")
        passive = {k: limits.check("passive_rider", k, v) for k, v in passive.items()}
    g, slope = limits.check("model", "g", g), limits.check("model", "slope", slope)
    frame, notes = _fitted_frame(rider, frame, fit_frame_size)
    v = dict(frame.values)
    v.update(load_passive_rider() if passive is None else passive)
    v.update(load_brake() if brake is None else load_brake(brake))
    v.update(load_contact())
    v.update(both_tyres(grip, tyre_front, tyre_rear))
    v.update(rider.segments())
    v.update(g=float(g), slope=float(slope), psi_pelvis=rider.pelvis_angle,
             psi_hand=rider.hand_angle, psi_foot=rider.foot_angle)
    _set_saddle(v, rider)
    posture = solve_posture(v, rider)
    return BrakingParameters(_relaxed_in(v, posture), frame, rider, grip, posture, notes)


def seated_posture(rider: Rider, frame: Frame | None = None, fit_frame_size=True) -> Posture:
    """The relaxed posture of ``rider`` on ``frame``, as :func:`assemble`
    solves it, without the tyres, brake and spring-dampers (which do not
    enter it): whether the rider can sit on the bike at all.

    Parameters
    ----------
    rider : ~bikemodels.braking.riders.Rider
        The rider.
    frame : Frame, optional
        Default the test bike, scaled to the rider's frame size as
        ``fit_frame_size`` says (as for :func:`assemble`).
    fit_frame_size : bool, optional
        Scale the frame to the rider (True) or keep it.

    Returns
    -------
    Posture

    Raises
    ------
    ~bikemodels.errors.ParameterError
        As :func:`solve_posture`: naming ``saddle_height`` (the pedals are
        out of reach), ``handlebar`` or ``pedal``.
    """
    frame, _ = _fitted_frame(rider, frame, fit_frame_size)
    v = dict(frame.values)
    v.update(rider.segments())
    v.update(psi_pelvis=rider.pelvis_angle, psi_hand=rider.hand_angle,
             psi_foot=rider.foot_angle)
    _set_saddle(v, rider)
    return solve_posture(v, rider)


def _fitted_frame(rider, frame, fit_frame_size):
    """(frame, notes): ``frame`` (default the test bike) scaled to the rider's size if asked."""
    frame = load_frame() if frame is None else frame
    notes = []
    if fit_frame_size and abs(frame.frame_size - rider.frame_size) > 1e-9:
        frame = frame.scaled_to(rider.frame_size)
        notes.append(f"frame scaled from {frame.name}")
    return frame, notes


def _set_saddle(v, rider):
    """Move the saddle G in ``v`` to the rider's height: B -> G along the frame's seat line."""
    height = rider.saddle_height if rider.saddle_height is not None else 0.9 * rider.inseam
    bg = np.array([v["G_x"] - v["B_x"], v["G_z"] - v["B_z"]])
    g_new = np.array([v["B_x"], v["B_z"]]) + height * bg / np.linalg.norm(bg)
    v["G_x"], v["G_z"] = float(g_new[0]), float(g_new[1])


def _relaxed_in(values, posture) -> dict:
    """``values`` with the springs relaxed in ``posture`` (rest angles and lengths)."""
    v = dict(values)
    for joint, angle in posture.angles.items():
        v[f"rest_{joint}"] = angle
    v["L0_arm"], v["L0_leg"] = posture.arm_length, posture.leg_length
    return v
