"""Riders: body sizes from a survey, segments from de Leva (1996), posture from the loops.

Statures, masses and crotch heights (standing inseam) of the 5th/50th/95th
percentile men and women are those of ANSUR II (Gordon et al. 2014, "2012
Anthropometric Survey of U.S. Army Personnel", NATICK/TR-15/007; unweighted
percentiles of the public data, 4,082 men and 1,986 women). Soldiers are not
the general population; the frame sizes they give (0.66 x inseam) fall on
the paper's Table 1 nonetheless.

Segment masses, centres of mass and radii of gyration: de Leva (1996),
"Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
J. Biomech. 29(9):1223-1230, Table 4; lengths scaled by stature over the
reference stature (1.741 m men, 1.735 m women), masses as fractions of the
body mass. Pitch inertia uses the transverse radius of gyration (rotation
about the medio-lateral axis). Each limb body stands for both sides.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

from ..errors import FileFormatError, ParameterError
from ..files import file_path, read_toml
from . import limits

DATA = Path(__file__).resolve().parent / "data"

# de Leva 1996 Table 4: L [m] of the reference subject, mass fraction,
# centre of mass from the FIRST endpoint (fraction of L), r_trans (fraction of L).
DE_LEVA = {
    "male": {
        "stature": 1.741,
        "head2": (0.2429, 0.0694, 0.5002, 0.315),      # vertex -> C7
        "upt": (0.1707, 0.1596, 0.2999, 0.454),        # suprasternale -> xiphoid
        "mpt": (0.2155, 0.1633, 0.4502, 0.383),        # xiphoid -> omphalion
        "lpt": (0.1457, 0.1117, 0.6115, 0.551),        # omphalion -> mid-hip joint centre
        "upper_arm": (0.2817, 0.0271, 0.5772, 0.269),
        "lower_arm": (0.2689, 0.0162, 0.4574, 0.265),
        "hand": (0.0862, 0.0061, 0.7900, 0.513),
        "thigh": (0.4222, 0.1416, 0.4095, 0.329),
        "shank": (0.4340, 0.0433, 0.4459, 0.249),
        "foot": (0.2581, 0.0137, 0.4415, 0.245),       # heel -> toe tip
    },
    "female": {
        "stature": 1.735,
        "head2": (0.2437, 0.0668, 0.4841, 0.295),
        "upt": (0.1425, 0.1545, 0.2077, 0.502),
        "mpt": (0.2053, 0.1465, 0.4512, 0.354),
        "lpt": (0.1815, 0.1247, 0.4920, 0.402),
        "upper_arm": (0.2751, 0.0255, 0.5754, 0.260),
        "lower_arm": (0.2643, 0.0138, 0.4559, 0.257),
        "hand": (0.0780, 0.0056, 0.7474, 0.454),
        "thigh": (0.3685, 0.1478, 0.3612, 0.364),
        "shank": (0.4323, 0.0481, 0.4416, 0.267),
        "foot": (0.2283, 0.0129, 0.4014, 0.279),
    },
}

ANATOMY_KEYS = ["ankle_from_heel", "ankle_above_sole", "ball_from_heel", "ball_above_sole",
                "foot_com_above_sole", "hip_above_seat", "hip_stature"]


@lru_cache(maxsize=None)
def anatomy() -> dict:
    """The shared anatomical assumptions of data/rider_anatomy.toml.

    Returns
    -------
    dict
        Foot landmarks (fractions of the heel-to-toe length, from the heel
        along the sole and up from it) and the hip above the seat (a fraction
        of the stature), by the names of :data:`ANATOMY_KEYS`.

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        If the file does not hold an [anatomy] table with exactly those keys.
    """
    path = DATA / "rider_anatomy.toml"
    table = read_toml(path).get("anatomy")
    if not isinstance(table, dict) or sorted(table) != sorted(ANATOMY_KEYS):
        raise FileFormatError(path, None, f"expected an [anatomy] table with {ANATOMY_KEYS}")
    return {key: float(table[key]) for key in ANATOMY_KEYS}


@dataclass(frozen=True)
class Rider:
    """One rider: body size and the posture choices not fixed by the loops.

    Parameters
    ----------
    name : str
        A label.
    sex : str
        ``"male"`` or ``"female"`` (selects de Leva's 1996 segment table).
    stature : float
        Standing height [m].
    mass : float
        Body mass [kg].
    inseam : float
        Standing crotch height [m].
    frame_size : float
        Seat-tube length of the bicycle [m] (Maier et al. 2017 Table 1).
    source : str, optional
        Where the numbers come from.
    pelvis_angle, hand_angle, foot_angle, head_angle : float, optional
        Segment axes from the frame's x axis [rad] (pelvis hip -> lumbar, hand
        wrist -> grip, foot heel -> toe, head C7 -> vertex).
    elbow_flexion : float, optional
        Elbow angle [rad], 0 a straight arm, below 150 degrees.
    saddle_height : float, optional
        Bottom bracket to saddle [m]; default 0.9 x inseam.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the field outside its limits (:mod:`bikemodels.braking.limits`)
        or of the wrong type.
    """

    name: str
    sex: str  # "male" or "female"
    stature: float  # m
    mass: float  # kg
    inseam: float  # m, standing crotch height
    frame_size: float  # m, Table 1 of Maier et al. 2017
    source: str = ""
    pelvis_angle: float = math.radians(65.0)  # pelvis axis (hip -> lumbar) from frame x
    hand_angle: float = math.radians(-30.0)  # hand axis (wrist -> grip) from frame x
    foot_angle: float = math.radians(-10.0)  # foot axis (heel -> toe) from frame x
    head_angle: float = math.radians(80.0)  # head axis (C7 -> vertex) from frame x
    elbow_flexion: float = math.radians(25.0)  # 0 = straight arm
    saddle_height: float | None = None  # m, B to G; None: 0.9 x inseam

    def __post_init__(self):
        if not isinstance(self.sex, str) or self.sex not in DE_LEVA:
            raise ParameterError("sex", f"must be 'male' or 'female', got {self.sex!r}")
        if not isinstance(self.name, str):
            raise ParameterError("name", f"must be a string, got {self.name!r}")
        for key in ("stature", "mass", "inseam", "frame_size"):
            value = getattr(self, key)
            lo, hi = limits.limits_of("rider", key)
            if limits.out_of_range("rider", key, value):
                raise ParameterError(key, f"must lie in [{lo}, {hi}] (SI units), got {value!r}")
        if not (0.0 <= self.elbow_flexion < math.radians(150.0)):
            raise ParameterError("elbow_flexion", "must lie in [0, 150) degrees (radians given)")
        for key in limits.ANGLES | ({"saddle_height"} if self.saddle_height is not None else set()):
            limits.check("rider", key, getattr(self, key))

    def with_(self, **changes) -> "Rider":
        """A copy with some fields changed, validated like a new rider.

        Parameters
        ----------
        **changes
            New values by field name (SI units, angles in radians).

        Returns
        -------
        Rider

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the field outside its limits.
        """
        return replace(self, **changes)

    def segments(self) -> dict:
        """Model parameters of the rider's bodies (de Leva 1996 scaled to the
        stature and mass; both sides of a limb lumped).

        Returns
        -------
        dict
            Masses ``m_*`` [kg], centre-of-mass distances ``d_*`` [m], pitch
            inertias ``I_*`` [kg m^2] and lengths ``L_*`` [m] of head, torso,
            pelvis, arms, hands, legs and feet, and the foot and hip landmarks [m].
        """
        table = DE_LEVA[self.sex]
        scale = self.stature / table["stature"]
        out = {}

        def seg(key):
            length, frac, com, r = table[key]
            length *= scale
            m = frac * self.mass
            return length, m, com * length, m * (r * length) ** 2

        L, m, c, I = seg("head2")
        out.update(m_head=m, d_head=L - c, I_head=I)  # centre measured from C7
        Lu, mu, cu, Iu = seg("upt")
        Lm, mm, cm, Im = seg("mpt")
        z_m, z_u = Lm - cm, Lm + Lu - cu  # from the omphalion (lumbar joint) upward
        m_t = mu + mm
        d_t = (mu * z_u + mm * z_m) / m_t
        I_t = Iu + Im + mu * (z_u - d_t) ** 2 + mm * (z_m - d_t) ** 2
        out.update(m_torso=m_t, d_torso=d_t, I_torso=I_t, L_torso=Lu + Lm)
        L, m, c, I = seg("lpt")
        out.update(m_pelvis=m, d_pelvis=L - c, I_pelvis=I, L_pelvis=L)
        for key in ("upper_arm", "lower_arm", "thigh", "shank"):
            L, m, c, I = seg(key)
            out.update({f"m_{key}": 2 * m, f"d_{key}": c, f"I_{key}": 2 * I, f"L_{key}": L})
        L, m, c, I = seg("hand")
        out.update(m_hand=2 * m, d_hand=c, I_hand=2 * I, L_grip=c)  # grip at the palm centre
        L, m, c, I = seg("foot")
        body = anatomy()
        ax, an = body["ankle_from_heel"], body["ankle_above_sole"]
        bx, bn = body["ball_from_heel"], body["ball_above_sole"]
        out.update(m_foot=2 * m, I_foot=2 * I,
                   foot_ca=c - ax * L, foot_cn=(body["foot_com_above_sole"] - an) * L,
                   ball_a=(bx - ax) * L, ball_n=(bn - an) * L)
        out.update(hip_dx=0.0,
                   hip_dz=body["hip_above_seat"] / body["hip_stature"] * self.stature)
        return out

    def to_dict(self) -> dict:
        """The rider as a table of the riders file (angles in degrees, ``*_deg``).

        Returns
        -------
        dict
            Readable back by :func:`rider_from_dict`.
        """
        d = {k: getattr(self, k) for k in ("name", "sex", "stature", "mass", "inseam",
                                           "frame_size", "source")}
        for key in ("pelvis_angle", "hand_angle", "foot_angle", "head_angle", "elbow_flexion"):
            d[key + "_deg"] = math.degrees(getattr(self, key))
        if self.saddle_height is not None:
            d["saddle_height"] = self.saddle_height
        return d


_ANGLE_KEYS = ("pelvis_angle", "hand_angle", "foot_angle", "head_angle", "elbow_flexion")
_RIDER_KEYS = {"name", "sex", "stature", "mass", "inseam", "frame_size", "source",
               "saddle_height"} | {k + "_deg" for k in _ANGLE_KEYS}


def rider_from_dict(d: dict, where="rider") -> Rider:
    """A rider from a table of a riders file.

    Parameters
    ----------
    d : dict
        ``sex``, ``stature`` [m], ``mass`` [kg], ``inseam`` [m],
        ``frame_size`` [m]; optional ``name``, ``source``, ``saddle_height``
        [m] and the angles as ``*_deg`` [degrees].
    where : str, optional
        The file and table, for messages.

    Returns
    -------
    Rider

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming ``where`` and the key: not a table, an unknown or missing key, a
        value of the wrong type or outside its limits.
    """
    if not isinstance(d, dict):
        raise FileFormatError(where, None, f"a rider must be a table, got {d!r}")
    unknown = set(d) - _RIDER_KEYS
    if unknown:
        raise FileFormatError(where, None, f"unknown rider keys {sorted(unknown)}; known: "
                              f"{sorted(_RIDER_KEYS)}")
    missing = {"sex", "stature", "mass", "inseam", "frame_size"} - set(d)
    if missing:
        raise FileFormatError(where, None, f"missing rider keys {sorted(missing)}")
    kwargs = {k: d[k] for k in ("sex", "stature", "mass", "inseam", "frame_size")}
    for key in ("name", "sex", "source"):
        if key in d and not isinstance(d[key], str):
            raise FileFormatError(where, None, f"{key} must be a string, got {d[key]!r}",
                                  key=key)
    for key in ("stature", "mass", "inseam", "frame_size", "saddle_height"):
        if key in d:
            why = limits.out_of_range("rider", key, d[key])
            if why:
                raise FileFormatError(where, None, why, key=key)
            kwargs[key] = float(d[key])
    for key in _ANGLE_KEYS:
        if key + "_deg" in d:
            value = d[key + "_deg"]
            why = limits.out_of_range("rider", key, math.radians(value)) \
                if isinstance(value, (int, float)) and not isinstance(value, bool) \
                else f"must be a number of degrees, got {value!r}"
            if why:
                raise FileFormatError(where, None, why, key=key + "_deg")
            kwargs[key] = math.radians(value)
    try:
        return Rider(name=str(d.get("name", "rider")), source=str(d.get("source", "")), **kwargs)
    except ParameterError as exc:  # a bound between keys (elbow flexion, sex): name the file
        raise FileFormatError(where, None, str(exc), key=exc.parameter) from None


def load_riders(path=DATA / "riders.toml") -> dict:
    """All riders of a TOML file of ``[riders.<name>]`` tables.

    Parameters
    ----------
    path : str or os.PathLike, optional
        The file; default the shipped data/riders.toml.

    Returns
    -------
    dict
        ``{name: Rider}`` in the file's order.

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file (and table): unreadable, no riders, or a rider that is
        not valid (see :func:`rider_from_dict`).
    """
    path = file_path(path)
    data = read_toml(path)
    riders = data.get("riders")
    if not isinstance(riders, dict) or not riders:
        raise FileFormatError(path, None, "expected [riders.<name>] tables")
    for name, entry in riders.items():
        if not isinstance(entry, dict):
            raise FileFormatError(path, None, f"riders.{name} must be a table "
                                  f"([riders.{name}]), got {entry!r}")
    return {name: rider_from_dict(dict(entry, name=name), f"{path} [riders.{name}]")
            for name, entry in riders.items()}


def load_rider(path) -> Rider:
    """One rider from a TOML file: a ``[rider]`` table, or a single
    ``[riders.<name>]``.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    Rider

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file: unreadable, several riders, or a rider that is not
        valid.
    """
    path = file_path(path)
    data = read_toml(path)
    if "rider" in data:
        if not isinstance(data["rider"], dict):
            raise FileFormatError(path, None, f"rider must be a [rider] table, got "
                                  f"{data['rider']!r}")
        return rider_from_dict(dict(data["rider"]), f"{path} [rider]")
    riders = load_riders(path)
    if len(riders) != 1:
        raise FileFormatError(path, None, "holds several riders; name one with --rider NAME")
    return next(iter(riders.values()))


RIDERS = None


def rider(name: str) -> Rider:
    """A shipped rider by name.

    Parameters
    ----------
    name : str
        ``test_rider`` (Maier et al. 2017) or an ANSUR II percentile rider,
        ``male_p5`` ... ``female_p95``.

    Returns
    -------
    Rider

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``rider``, for an unknown name (the message lists the known
        ones).
    """
    global RIDERS
    if RIDERS is None:
        RIDERS = load_riders()
    if not isinstance(name, str) or name not in RIDERS:
        raise ParameterError("rider", f"unknown rider {name!r}; known: {', '.join(RIDERS)}")
    return RIDERS[name]


def rider_names():
    """The names of the shipped riders.

    Returns
    -------
    list of str
    """
    rider("test_rider")
    return list(RIDERS)
