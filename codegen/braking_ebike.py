"""In-plane braking model of a front-suspension e-bike with a passive rider.

After Maier, Györfi, Wrede, Kasper, "Design and validation of a multi-body
model of a front suspension bicycle and a passive rider for braking dynamics
investigations", Multibody System Dynamics (2017/2018): the bicycle and the
rider move in the mid-plane (longitudinal, vertical, pitch).

Bodies (15): rear wheel, frame (with the data-acquisition box and the
saddle as point masses of it), stanchion tube + stem + handlebar (steer
locked: rigid with the frame), dip tube (prismatic fork joint along the
steer axis), front wheel; the massless saddle slider between the two
prismatic saddle joints; rider: head + neck, torso, pelvis, upper arm,
lower arm, hand, upper leg, lower leg, foot (each limb body stands for both
sides: twice the segment mass and inertia).

Axes (ISO 8855 in the plane): x forward along the road, z up, y left;
pitch is a rotation about y, positive nose down; wheel spin about y,
positive when rolling forward. Frame-fixed points are given in frame axes
relative to the rear hub A (the paper's fixed points A-G, Table 2).
Rider segment directions are angles psi in the frame's x-z plane measured
from frame x towards frame z (psi = 90 deg points straight up the frame).

Coordinates (16, u = q'):
  x, z          rear hub A in the road frame [m]
  pitch         frame pitch [rad], positive nose down
  theta_R       rear wheel rotation relative to the frame [rad]
  fork          fork compression along the steer axis [m], 0 = top-out
  theta_F       front wheel rotation relative to the dip tube [rad]
  seat_x, seat_z  pelvis on the saddle: the two prismatic saddle joints,
                frame axes, from the saddle point G [m]
  spine, neck   torso relative to pelvis, head relative to torso [rad]
  shoulder, elbow, wrist   arm chain, each relative to its parent [rad]
  hip, knee, ankle         leg chain, each relative to its parent [rad]
The pelvis keeps the frame's orientation (two prismatic joints, no hinge).
Holonomic closures (6): the hand's grip point on the handlebar grip H and
the hand's angle fixed in the frame; the foot's ball on the pedal point
and the foot's angle fixed in the frame. Dependent coordinates: shoulder,
elbow, wrist, hip, knee, ankle; 16 - 6 = 10 degrees of freedom.

Forces: fork spring-damper with smooth stiff end stops at 0 and the travel;
saddle: a smooth unilateral seat contact, upper and fore-aft travel stops,
fore-aft damping; rider: linear spring-dampers wrist-shoulder and
ankle-hip, rotational spring-dampers at ankle, hip, spine, neck, shoulder,
wrist; tyres: radial spring-damper that never pulls (smooth lift-off),
each wheel's own pure-longitudinal Magic Formula (MF 5.2 or 6.1, every
term at zero camber; codegen/tyre_mf.py) of its transient slip with a
smooth low-speed floor, rolling-resistance moment; brakes: line pressure -> clamp
force -> pad friction (2/pi) mu F_N atan(v / v_char) at an effective rotor
radius; drive torque on the rear wheel; gravity rotated by the road slope.
"""
from __future__ import annotations

import math

import sympy as sm
import sympy.physics.mechanics as me

from . import tyre_mf
from .spec import Event, Lookup, ModelSpec, Output, Quantity

NAME = "braking_ebike"

TWO_OVER_PI = sm.Float(2 / math.pi, 17)  # a number: strict C99 has no M_PI

_FRAME = "frame axes from the rear hub A"
# name, unit, meaning
PARAMETERS = [
    ("g", "m/s^2", "gravitational acceleration"),
    ("slope", "rad", "road gradient, positive uphill"),
    # -- frame fixed points (Table 2), frame axes from A --
    ("B_x", "m", f"crank bearing B, x ({_FRAME})"),
    ("B_z", "m", "crank bearing B, z"),
    ("C_x", "m", "steer axis lower point C (head tube / down tube), x"),
    ("C_z", "m", "steer axis lower point C, z"),
    ("D_x", "m", "steer axis upper point D (head tube / top tube), x"),
    ("D_z", "m", "steer axis upper point D, z"),
    ("F_x", "m", "front hub F at fork top-out, x"),
    ("F_z", "m", "front hub F at fork top-out, z"),
    ("G_x", "m", "saddle point G (pelvis seat contact, unloaded saddle), x"),
    ("G_z", "m", "saddle point G, z"),
    ("H_x", "m", "handlebar grip point H, x"),
    ("H_z", "m", "handlebar grip point H, z"),
    ("pedal_dx", "m", "pedal contact point forward of B (0: mean of the two horizontal pedals)"),
    ("pedal_dz", "m", "pedal contact point above B"),
    # -- bicycle masses --
    ("m_frame", "kg", "frame mass (with drive unit and battery)"),
    ("frame_cx", "m", "frame centre of mass, x"),
    ("frame_cz", "m", "frame centre of mass, z"),
    ("I_frame", "kg m^2", "frame pitch inertia about its centre of mass"),
    ("m_das", "kg", "data-acquisition box mass (the sensor position)"),
    ("das_x", "m", "data-acquisition box centre, x"),
    ("das_z", "m", "data-acquisition box centre, z"),
    ("I_das", "kg m^2", "data-acquisition box pitch inertia"),
    ("m_saddle", "kg", "saddle mass, at G"),
    ("m_stanchion", "kg", "stanchion tube + fork crown + steer tube + stem mass"),
    ("stanchion_cx", "m", "stanchion centre of mass, x"),
    ("stanchion_cz", "m", "stanchion centre of mass, z"),
    ("I_stanchion", "kg m^2", "stanchion pitch inertia"),
    ("m_handlebar", "kg", "handlebar mass, at H"),
    ("m_dip", "kg", "dip tube (lower fork) mass"),
    ("dip_c", "m", "dip tube centre of mass above the front hub, along the steer axis"),
    ("I_dip", "kg m^2", "dip tube pitch inertia"),
    ("m_wheel_R", "kg", "rear wheel mass (rim, hub, tyre, tube)"),
    ("I_wheel_R", "kg m^2", "rear wheel spin inertia"),
    ("m_wheel_F", "kg", "front wheel mass"),
    ("I_wheel_F", "kg m^2", "front wheel spin inertia"),
    # -- fork --
    ("k_fork", "N/m", "fork spring stiffness"),
    ("c_fork", "N s/m", "fork damping"),
    ("fork_travel", "m", "fork travel (bottom-out stop)"),
    ("k_stop", "N/m", "end-stop stiffness (fork and saddle)"),
    ("c_stop", "N s/m", "end-stop damping (fork and saddle)"),
    ("e_contact", "m", "smoothing length of contacts and stops"),
    ("e_force", "N", "smoothing force of the never-pulling contact law"),
    # -- tyres: radius and radial spring-damper (Table 2, both wheels) --
    ("R0", "m", "tyre unloaded radius (static radius of Table 2)"),
    ("k_tyre", "N/m", "tyre radial stiffness"),
    ("c_tyre", "N s/m", "tyre radial damping"),
    ("sigma_min", "m", "relaxation length floor: sqrt(sigma^2 + sigma_min^2) (lifted wheel)"),
    ("v_low", "m/s", "slip denominator floor: kappa = -Vsx / sqrt(Vx^2 + v_low^2)"),
    ("v_roll", "m/s", "rolling-resistance sign smoothing speed"),
    # -- brakes --
    ("mu_pad", "-", "brake pad friction coefficient"),
    ("A_piston", "m^2", "caliper piston area acting on one pad"),
    ("r_brake_F", "m", "front effective rotor (pad) radius"),
    ("r_brake_R", "m", "rear effective rotor (pad) radius"),
    ("v_char", "m/s", "characteristic pad sliding speed of the atan friction law"),
    ("lock_ratio", "-", "front lock-up event: wheel circumferential speed below this "
                        "fraction of the road speed"),
]

# Each wheel's pure-longitudinal Magic Formula (TIR key names; the slot of
# key K on the rear wheel is K_R, on the front K_F): every term of Fx0,
# Kxk and the relaxation length of MF 5.2 (PAC2002) and MF 6.1/6.2 at zero
# camber (Pacejka 2012 eqs. 4.E1-4.E18, codegen/tyre_mf.py), in one form:
# an MF 5.2 file sets the MF 6 terms so that they drop out (A_MU = 1 makes
# LMUX' = LMUX; DPI = 0; CX_INV = 0), an MF 6 file sets PTX = 0. Camber is
# zero in the plane, so PDX3 has no effect and no slot.
TYRE_COEFFICIENTS = [
    ("FNOMIN", "N", "nominal load"),
    ("LFZO", "-", "nominal load scaling"),
    ("PCX1", "-", "shape factor Cx"),
    ("PDX1", "-", "peak friction at FNOMIN"),
    ("PDX2", "-", "peak friction load variation"),
    ("PEX1", "-", "curvature at FNOMIN"),
    ("PEX2", "-", "curvature load variation"),
    ("PEX3", "-", "curvature load variation, quadratic"),
    ("PEX4", "-", "curvature asymmetry (driving against braking)"),
    ("PKX1", "-", "slip stiffness Kxk / Fz at FNOMIN"),
    ("PKX2", "-", "slip stiffness load variation"),
    ("PKX3", "-", "slip stiffness exponent"),
    ("PHX1", "-", "horizontal shift SHx at FNOMIN"),
    ("PHX2", "-", "horizontal shift load variation"),
    ("PVX1", "-", "vertical shift SVx / Fz at FNOMIN"),
    ("PVX2", "-", "vertical shift load variation"),
    ("PPX1", "-", "MF 6: slip stiffness, linear pressure term"),
    ("PPX2", "-", "MF 6: slip stiffness, quadratic pressure term"),
    ("PPX3", "-", "MF 6: peak friction, linear pressure term"),
    ("PPX4", "-", "MF 6: peak friction, quadratic pressure term"),
    ("DPI", "-", "MF 6: inflation pressure offset (p - NOMPRES) / NOMPRES (0 in MF 5.2)"),
    ("A_MU", "-", "degressive friction constant of LMUX' in SVx (Pacejka 2012 eq. 4.E8): "
                  "10 in MF 6, 1 in MF 5.2 (LMUX' = LMUX)"),
    ("LMUX", "-", "friction scaling (road grip)"),
    ("LKX", "-", "slip stiffness scaling (road grip)"),
    ("LEX", "-", "curvature scaling (road grip)"),
    ("LCX", "-", "shape scaling (road grip)"),
    ("LHX", "-", "horizontal shift scaling"),
    ("LVX", "-", "vertical shift scaling"),
    ("PTX1", "-", "MF 5.2 relaxation length sigma / R0 at FNOMIN"),
    ("PTX2", "-", "MF 5.2 relaxation length load variation"),
    ("PTX3", "-", "MF 5.2 relaxation length exponent: exp(-PTX3 dfz)"),
    ("LSGKP", "-", "MF 5.2 relaxation length scaling"),
    ("CX_INV", "m/N", "MF 6: 1 / LONGITUDINAL_STIFFNESS, relaxation length Kxk / Cx (0 in "
                      "MF 5.2)"),
    ("PCFX1", "-", "MF 6: longitudinal carcass stiffness, linear load term"),
    ("PCFX2", "-", "MF 6: longitudinal carcass stiffness, quadratic load term"),
    ("PCFX3", "-", "MF 6: longitudinal carcass stiffness, pressure term"),
    ("QSY1", "-", "rolling resistance moment coefficient My / (R0 Fz)"),
]
TYRE_WHEELS = (("R", "rear"), ("F", "front"))
for _tag, _wheel in TYRE_WHEELS:
    PARAMETERS += [(f"{_key}_{_tag}", _unit, f"{_wheel} tyre MF {_key}: {_meaning}")
                   for _key, _unit, _meaning in TYRE_COEFFICIENTS]

# Rider segments: mass, centre of mass along the segment, pitch inertia.
_SEGMENTS = [
    ("head", "head and neck (de Leva 'head2', vertex-C7)", "from the neck joint"),
    ("torso", "torso (de Leva UPT + MPT)", "from the lumbar joint"),
    ("pelvis", "pelvis (de Leva LPT)", "from the hip joint"),
    ("upper_arm", "both upper arms", "from the shoulder"),
    ("lower_arm", "both forearms", "from the elbow"),
    ("hand", "both hands", "from the wrist"),
    ("thigh", "both upper legs", "from the hip"),
    ("shank", "both lower legs", "from the knee"),
]
for _name, _what, _origin in _SEGMENTS:
    PARAMETERS += [
        (f"m_{_name}", "kg", f"{_what}: mass"),
        (f"d_{_name}", "m", f"{_what}: centre of mass along the segment, {_origin}"),
        (f"I_{_name}", "kg m^2", f"{_what}: pitch inertia about the centre of mass"),
    ]
PARAMETERS += [
    ("L_torso", "m", "lumbar joint to shoulder/neck joint"),
    ("L_pelvis", "m", "hip joint to lumbar joint"),
    ("L_upper_arm", "m", "shoulder to elbow"),
    ("L_lower_arm", "m", "elbow to wrist"),
    ("L_grip", "m", "wrist to the grip point (on the handlebar)"),
    ("L_thigh", "m", "hip to knee"),
    ("L_shank", "m", "knee to ankle"),
    ("m_foot", "kg", "both feet: mass"),
    ("I_foot", "kg m^2", "both feet: pitch inertia about the centre of mass"),
    ("foot_ca", "m", "foot centre of mass from the ankle, along the foot axis"),
    ("foot_cn", "m", "foot centre of mass from the ankle, normal to the axis (up positive)"),
    ("ball_a", "m", "ball of the foot (pedal contact) from the ankle, along the foot axis"),
    ("ball_n", "m", "ball of the foot from the ankle, normal to the axis (up positive)"),
    ("hip_dx", "m", "hip joint forward of the seat contact point"),
    ("hip_dz", "m", "hip joint above the seat contact point"),
    ("psi_pelvis", "rad", "pelvis direction (hip to lumbar), fixed in the frame"),
    ("psi_hand", "rad", "hand direction (wrist to grip), fixed in the frame"),
    ("psi_foot", "rad", "foot axis direction (heel to toe), fixed in the frame"),
    # -- rider spring-dampers --
    ("k_arm", "N/m", "arm spring wrist-shoulder (elbow properties)"),
    ("c_arm", "N s/m", "arm damper wrist-shoulder"),
    ("L0_arm", "m", "arm spring rest length"),
    ("k_leg", "N/m", "leg spring ankle-hip (knee properties)"),
    ("c_leg", "N s/m", "leg damper ankle-hip"),
    ("L0_leg", "m", "leg spring rest length"),
]
ROTATIONAL_JOINTS = ["ankle", "hip", "spine", "neck", "shoulder", "wrist"]
for _joint in ROTATIONAL_JOINTS:
    PARAMETERS += [
        (f"k_{_joint}", "N m/rad", f"{_joint} rotational stiffness"),
        (f"c_{_joint}", "N m s/rad", f"{_joint} rotational damping"),
        (f"rest_{_joint}", "rad", f"{_joint} rest angle (the relaxed sitting posture)"),
    ]
PARAMETERS += [
    ("k_seat", "N/m", "seat contact stiffness (saddle and buttocks), vertical"),
    ("c_seat", "N s/m", "seat contact damping, vertical"),
    ("seat_rise", "m", "upper travel of the vertical saddle joint (stop)"),
    ("seat_travel", "m", "fore-aft travel of the longitudinal saddle joint (+-, stops)"),
    ("k_seat_x", "N/m", "fore-aft stiffness on the saddle (shear of tissue and clothes)"),
    ("c_seat_x", "N s/m", "fore-aft damping on the saddle"),
]

COORDINATES = [
    ("x", "m", "rear hub A, along the road (forward)"),
    ("z", "m", "rear hub A, height above the road"),
    ("pitch", "rad", "frame pitch, positive nose down (ISO 8855)"),
    ("theta_R", "rad", "rear wheel rotation relative to the frame, positive rolling forward"),
    ("fork", "m", "fork compression along the steer axis, 0 = top-out"),
    ("theta_F", "rad", "front wheel rotation relative to the dip tube"),
    ("seat_x", "m", "pelvis forward of the saddle point G (frame x)"),
    ("seat_z", "m", "pelvis above the saddle point G (frame z); < 0 compresses the saddle"),
    ("spine", "rad", "torso relative to the pelvis"),
    ("neck", "rad", "head relative to the torso"),
    ("shoulder", "rad", "upper arm relative to the torso"),
    ("elbow", "rad", "forearm relative to the upper arm"),
    ("wrist", "rad", "hand relative to the forearm"),
    ("hip", "rad", "thigh relative to the pelvis"),
    ("knee", "rad", "shank relative to the thigh"),
    ("ankle", "rad", "foot relative to the shank"),
]

INPUTS = [
    ("p_front", "Pa", "front brake line pressure"),
    ("p_rear", "Pa", "rear brake line pressure"),
    ("T_drive", "N m", "drive torque on the rear wheel (reaction on the frame)"),
]


def _quantities(table):
    return [Quantity(name, sm.Symbol(name, real=True), unit, meaning)
            for name, unit, meaning in table]


def _pos(x, e):
    """Smooth max(x, 0): (x + sqrt(x^2 + e^2)) / 2."""
    return (x + sm.sqrt(x ** 2 + e ** 2)) / 2


def _pos_energy(x, e):
    """Integral of _pos(x, e) dx, zero far below 0."""
    r = sm.sqrt(x ** 2 + e ** 2)
    # e^2 asinh(x / e) written as a log: every back end (C, CasADi) has log
    return (x ** 2 + x * r + e ** 2 * sm.log((x + r) / e)) / 4


def unilateral(depth, rate, k, c, e, e_force):
    """Contact force of a compliant stop: pushes, never pulls, smooth everywhere.

    depth > 0 is penetration. Spring k * pos(depth) plus damping fading in
    with the contact (weight pos(depth) / sqrt(depth^2 + e^2) in (0, 1)); the
    sum is passed through a smooth max with ``e_force`` so the damper cannot
    pull while the contact opens."""
    weight = _pos(depth, e) / sm.sqrt(depth ** 2 + e ** 2)
    return _pos(k * _pos(depth, e) + c * rate * weight, e_force)


def _dir(angle):
    return sm.Matrix([sm.cos(angle), sm.sin(angle)])


def build() -> ModelSpec:
    params = _quantities(PARAMETERS)
    P = {qty.name: qty.symbol for qty in params}
    coords = [Quantity(n, me.dynamicsymbols(n), unit, meaning) for n, unit, meaning in COORDINATES]
    speeds = [Quantity("u_" + c.name, me.dynamicsymbols("u_" + c.name), c.unit + "/s",
                       "rate of " + c.name) for c in coords]
    inputs = _quantities(INPUTS)
    # Work in plain symbols; the spec gets dynamic symbols at the end.
    q = [sm.Symbol(f"Q_{c.name}", real=True) for c in coords]
    u = [sm.Symbol(f"U_{c.name}", real=True) for c in coords]
    Q = dict(zip([c.name for c in coords], q))
    U = dict(zip([c.name for c in coords], u))
    p_front, p_rear, T_drive = (qty.symbol for qty in inputs)
    uv = sm.Matrix(u)

    def vel(expr):
        """Time derivative of an expression of q (q' = u)."""
        return (sm.Matrix([expr]).jacobian(q) * uv)[0] if not isinstance(expr, sm.Matrix) \
            else expr.jacobian(q) * uv

    pitch = Q["pitch"]
    cp, sp = sm.cos(pitch), sm.sin(pitch)
    rot = sm.Matrix([[cp, sp], [-sp, cp]])  # frame axes -> road axes (pitch nose down)
    origin = sm.Matrix([Q["x"], Q["z"]])

    def world(local):
        return origin + rot * local

    def pt(nx, nz):
        return sm.Matrix([P[nx], P[nz]])

    # -- bicycle geometry (frame axes) --
    axis = pt("D_x", "D_z") - pt("C_x", "C_z")
    axis = axis / sm.sqrt(axis.dot(axis))  # steer axis, pointing up
    hub_F = pt("F_x", "F_z") + Q["fork"] * axis
    grip = pt("H_x", "H_z")
    pedal = pt("B_x", "B_z") + sm.Matrix([P["pedal_dx"], P["pedal_dz"]])

    # -- rider chain (frame axes) --
    seat = pt("G_x", "G_z") + sm.Matrix([Q["seat_x"], Q["seat_z"]])
    hip_pt = seat + sm.Matrix([P["hip_dx"], P["hip_dz"]])
    psi_pel = P["psi_pelvis"]
    lumbar = hip_pt + P["L_pelvis"] * _dir(psi_pel)
    psi_torso = psi_pel + Q["spine"]
    shoulder_pt = lumbar + P["L_torso"] * _dir(psi_torso)
    psi_head = psi_torso + Q["neck"]
    psi_ua = psi_torso + Q["shoulder"]
    elbow_pt = shoulder_pt + P["L_upper_arm"] * _dir(psi_ua)
    psi_fa = psi_ua + Q["elbow"]
    wrist_pt = elbow_pt + P["L_lower_arm"] * _dir(psi_fa)
    psi_hd = psi_fa + Q["wrist"]
    grip_pt = wrist_pt + P["L_grip"] * _dir(psi_hd)
    psi_th = psi_pel + Q["hip"]
    knee_pt = hip_pt + P["L_thigh"] * _dir(psi_th)
    psi_sh = psi_th + Q["knee"]
    ankle_pt = knee_pt + P["L_shank"] * _dir(psi_sh)
    psi_ft = psi_sh + Q["ankle"]
    normal_ft = sm.Matrix([-sm.sin(psi_ft), sm.cos(psi_ft)])  # axis turned by +90 deg
    ball_pt = ankle_pt + P["ball_a"] * _dir(psi_ft) + P["ball_n"] * normal_ft

    # Bodies: (name, mass, inertia, centre in frame axes, local angle psi or
    # None for frame-fixed, extra spin coordinate for wheels).
    frame_rate = U["pitch"]
    bodies = []

    def body(name, mass, inertia, local, omega):
        bodies.append((name, mass, inertia, world(local), omega))

    body("frame", P["m_frame"], P["I_frame"], pt("frame_cx", "frame_cz"), frame_rate)
    body("das", P["m_das"], P["I_das"], pt("das_x", "das_z"), frame_rate)
    body("saddle", P["m_saddle"], 0, pt("G_x", "G_z"), frame_rate)
    body("stanchion", P["m_stanchion"], P["I_stanchion"], pt("stanchion_cx", "stanchion_cz"),
         frame_rate)
    body("handlebar", P["m_handlebar"], 0, grip, frame_rate)
    body("dip_tube", P["m_dip"], P["I_dip"], hub_F + P["dip_c"] * axis, frame_rate)
    body("wheel_R", P["m_wheel_R"], P["I_wheel_R"], sm.zeros(2, 1), frame_rate + U["theta_R"])
    body("wheel_F", P["m_wheel_F"], P["I_wheel_F"], hub_F, frame_rate + U["theta_F"])

    def segment(name, start, angle):
        omega = frame_rate - vel(angle)
        body(name, P[f"m_{name}"], P[f"I_{name}"], start + P[f"d_{name}"] * _dir(angle), omega)

    segment("pelvis", hip_pt, psi_pel)
    segment("torso", lumbar, psi_torso)
    segment("head", shoulder_pt, psi_head)
    segment("upper_arm", shoulder_pt, psi_ua)
    segment("lower_arm", elbow_pt, psi_fa)
    segment("hand", wrist_pt, psi_hd)
    segment("thigh", hip_pt, psi_th)
    segment("shank", knee_pt, psi_sh)
    body("foot", P["m_foot"], P["I_foot"],
         ankle_pt + P["foot_ca"] * _dir(psi_ft) + P["foot_cn"] * normal_ft,
         frame_rate - vel(psi_ft))

    # -- mass matrix, velocity terms, gravity, kinetic energy --
    n = len(q)
    M = sm.zeros(n, n)
    F = sm.zeros(n, 1)
    kinetic = 0
    potential = 0
    gravity = P["g"] * sm.Matrix([-sm.sin(P["slope"]), -sm.cos(P["slope"])])
    total_mass = 0
    com = sm.zeros(2, 1)
    for name, mass, inertia, r, omega in bodies:
        J = r.jacobian(q)
        a = sm.Matrix([omega]).jacobian(u)  # omega = a u (constant coefficients)
        M += mass * J.T * J + inertia * a.T * a
        v = J * uv
        bias = v.jacobian(q) * uv
        F += J.T * (mass * gravity - mass * bias)
        kinetic += (mass * v.dot(v) + inertia * omega ** 2) / 2
        potential += -mass * gravity.dot(r)
        total_mass += mass
        com += mass * r
    com = com / total_mass

    def generalized(force_along, rate_expr):
        """Generalised force of a scalar force acting along a velocity expr (linear in u)."""
        return sm.Matrix([rate_expr]).jacobian(u).T * force_along

    e, eF = P["e_contact"], P["e_force"]

    # -- fork: spring, damper, smooth end stops --
    s, sd = Q["fork"], U["fork"]
    fork_force = (P["k_fork"] * s + P["c_fork"] * sd
                  + unilateral(s - P["fork_travel"], sd, P["k_stop"], P["c_stop"], e, eF)
                  - unilateral(-s, -sd, P["k_stop"], P["c_stop"], e, eF))
    F += generalized(-fork_force, sd)
    potential += (P["k_fork"] * s ** 2 / 2 + P["k_stop"] * _pos_energy(s - P["fork_travel"], e)
                  + P["k_stop"] * _pos_energy(-s, e))

    # -- saddle: unilateral seat contact, travel stops, fore-aft damping --
    sz, szd, sx, sxd = Q["seat_z"], U["seat_z"], Q["seat_x"], U["seat_x"]
    seat_force_z = (unilateral(-sz, -szd, P["k_seat"], P["c_seat"], e, eF)
                    - unilateral(sz - P["seat_rise"], szd, P["k_stop"], P["c_stop"], e, eF))
    seat_force_x = (-P["k_seat_x"] * sx - P["c_seat_x"] * sxd
                    - unilateral(sx - P["seat_travel"], sxd, P["k_stop"], P["c_stop"], e, eF)
                    + unilateral(-sx - P["seat_travel"], -sxd, P["k_stop"], P["c_stop"], e, eF))
    F += generalized(seat_force_z, szd) + generalized(seat_force_x, sxd)
    potential += (P["k_seat"] * _pos_energy(-sz, e) + P["k_seat_x"] * sx ** 2 / 2
                  + P["k_stop"] * (_pos_energy(sz - P["seat_rise"], e)
                                   + _pos_energy(sx - P["seat_travel"], e)
                                   + _pos_energy(-sx - P["seat_travel"], e)))

    # -- rider spring-dampers --
    def linear_spring(a_pt, b_pt, k, c, rest):
        d = b_pt - a_pt
        length = sm.sqrt(d.dot(d))
        rate = vel(length)
        return generalized(-(k * (length - rest) + c * rate), rate), k * (length - rest) ** 2 / 2

    for a_pt, b_pt, key in ((shoulder_pt, wrist_pt, "arm"), (hip_pt, ankle_pt, "leg")):
        force, energy = linear_spring(a_pt, b_pt, P[f"k_{key}"], P[f"c_{key}"], P[f"L0_{key}"])
        F += force
        potential += energy
    for joint in ROTATIONAL_JOINTS:
        angle, rate = Q[joint], U[joint]
        k, c, rest = P[f"k_{joint}"], P[f"c_{joint}"], P[f"rest_{joint}"]
        F += generalized(-(k * (angle - rest) + c * rate), rate)
        potential += k * (angle - rest) ** 2 / 2

    # -- tyres --
    tyre_out = []
    tyre_energy = 0
    # Transient slip (first-order states, single contact point, Pacejka 2012
    # ch. 7 in MFeval's form): sigma kappa'' = -Vsx - V kappa', with the MF 5.2
    # load-dependent relaxation length (codegen/tyre_mf.py) times the secant
    # ratio (slip dependence), floored smoothly, and V = sqrt(Vx^2 + v_low^2)
    # so nothing divides by zero.
    states = [Quantity("kappa_R", sm.Symbol("kappa_R", real=True), "-",
                       "rear tyre transient longitudinal slip (ISO-W, -1 locked)"),
              Quantity("kappa_F", sm.Symbol("kappa_F", real=True), "-",
                       "front tyre transient longitudinal slip")]
    state_rates = []
    wheels = (("R", sm.zeros(2, 1), frame_rate + U["theta_R"]),
              ("F", hub_F, frame_rate + U["theta_F"]))
    tyre = {}
    lookups = []
    for (tag, hub_local, spin), state in zip(wheels, states):
        centre = world(hub_local)
        vc = vel(centre)
        # Road height profile z_road(x) (the paper's RDF idea): its height and
        # slope under the hub are table lookups (plain symbols here, filled
        # natively; 0 on a flat road). The contact stays a radial point
        # follower under the hub: deflection R0 - (hub height above the road).
        road_z, road_slope = sm.symbols(f"road_z_{tag} road_slope_{tag}", real=True)
        lookups.append(Lookup(f"road_{tag}", "road", centre[0], road_z, road_slope, "m", "m",
                              f"road height under the {'rear' if tag == 'R' else 'front'} "
                              "hub, at the hub's x along the road"))
        height = centre[1] - road_z
        depth = P["R0"] - height
        depth_rate = -(vc[1] - road_slope * vc[0])
        fz = unilateral(depth, depth_rate, P["k_tyre"], P["c_tyre"], e, eF)
        tyre_energy += P["k_tyre"] * _pos_energy(depth, e)
        r_eff = P["R0"] - _pos(depth, e)  # loaded radius in contact, R0 in the air
        # along the road: its unit tangent (1, slope) / along under the hub
        along = sm.sqrt(1 + road_slope ** 2)
        vx = (vc[0] + road_slope * vc[1]) / along  # the hub's speed along the road
        vsx = vx - spin * r_eff  # slip speed of the contact (> 0 braking)
        speed = sm.sqrt(vx ** 2 + P["v_low"] ** 2)
        kappa = -vsx / speed  # kinematic slip (output only)
        # one MF form for both versions (TYRE_COEFFICIENTS): the MF 6.1 Fx0
        # at the pressure offset DPI (NOMPRES 1, pressure 1 + DPI gives
        # dpi = DPI), its LMUX' with the wheel's A_MU
        c = {key: P[f"{key}_{tag}"] for key, _, _ in TYRE_COEFFICIENTS}
        mf = dict(c, NOMPRES=1, UNLOADED_RADIUS=P["R0"])
        terms = tyre_mf.fx0_terms(state.symbol, fz, mf, "6.1", pressure=1 + c["DPI"],
                                  a_mu=c["A_MU"])
        fx, kxk, shx, svx = terms["fx0"], terms["kxk"], terms["shx"], terms["svx"]
        fz0 = c["LFZO"] * c["FNOMIN"]
        dfz = (sm.Max(fz, 0) - fz0) / fz0
        carcass = (1 + c["PCFX1"] * dfz + c["PCFX2"] * dfz ** 2) * (1 + c["PCFX3"] * c["DPI"])
        sigma = (tyre_mf.relaxation_length_expression(fz, mf, "5.2")
                 + kxk * c["CX_INV"] / carcass)
        # slip dependence (bikemodels.tyre.transient): sigma times the secant
        # ratio (Fx0(k) - SVx) / (Kxk (k + SHx)), 1 in the linear range,
        # mu_slide Fz / Kxk when sliding, so a locked wheel does not store a
        # whole relaxation length of carcass deflection; written smooth
        # through k + SHx = 0
        k, eps = state.symbol + shx, sm.Float(1e-4)
        secant = ((fx - svx) * k + kxk * eps ** 2) / (kxk * (k ** 2 + eps ** 2) + sm.Float(1e-9))
        sigma = sm.sqrt((sigma * secant) ** 2 + P["sigma_min"] ** 2)
        state_rates.append((-vsx - speed * state.symbol) / sigma)
        # Material point of the wheel at the contact: centre - height z. Fz acts
        # along the gradient of the deflection, (-slope, 1) Fz: the normal of
        # the profile, so the tyre spring is conservative over a bump; Fx
        # along the profile's tangent, at the material point.
        v_material_along = (vc[0] - spin * height + road_slope * vc[1]) / along
        F += generalized(fx, v_material_along) + generalized(fz, -depth_rate)
        my = -c["QSY1"] * P["R0"] * fz * spin * P["R0"] / sm.sqrt(
            (spin * P["R0"]) ** 2 + P["v_roll"] ** 2)
        F += generalized(my, spin)
        tyre[tag] = dict(fz=fz, fx=fx, kappa=kappa, depth=depth, vx=vx, centre=centre, vsx=vsx)
        tyre_out += [fz, fx, kappa, depth, vx, vsx, state.symbol]
    potential += tyre_energy

    # -- brakes and drive (wheel relative to the frame / dip tube) --
    def brake_torque(pressure, radius, rel_rate):
        clamp = pressure * P["A_piston"]
        return 2 * P["mu_pad"] * clamp * radius * TWO_OVER_PI * sm.atan(
            rel_rate * radius / P["v_char"])

    T_F = brake_torque(p_front, P["r_brake_F"], U["theta_F"])
    T_R = brake_torque(p_rear, P["r_brake_R"], U["theta_R"])
    F += generalized(-T_F, U["theta_F"]) + generalized(T_drive - T_R, U["theta_R"])

    # -- closures --
    # All six are holonomic, h(q) = 0: the grip and the ball of the foot on
    # their points, the hand's and the foot's angle fixed in the frame.
    position_closure = list(grip_pt - grip) + list(ball_pt - pedal)
    angle_closure = [psi_hd - P["psi_hand"], psi_ft - P["psi_foot"]]
    holonomic = position_closure + angle_closure
    holonomic_names = ["hand_x", "hand_z", "foot_x", "foot_z", "hand_angle", "foot_angle"]
    dependent = ["shoulder", "elbow", "hip", "knee", "wrist", "ankle"]

    # -- outputs --
    sensor = world(pt("das_x", "das_z"))
    v_sensor = vel(sensor)
    J_sensor = v_sensor.jacobian(u)
    bias_sensor = v_sensor.jacobian(q) * uv
    # accelerations in frame axes: R^T (J u' + bias)
    frame_x = sm.Matrix([cp, -sp])
    frame_z = sm.Matrix([sp, cp])
    sensor_rows = list(frame_x.T * J_sensor) + list(frame_z.T * J_sensor)
    sensor_bias = [(frame_x.T * bias_sensor)[0], (frame_z.T * bias_sensor)[0]]
    points = list(com) + list(tyre["R"]["centre"]) + list(tyre["F"]["centre"]) \
        + list(sensor) + [total_mass]
    rider_points = []
    for point in (seat, hip_pt, lumbar, shoulder_pt, elbow_pt, wrist_pt, grip_pt, knee_pt,
                  ankle_pt, ball_pt, shoulder_pt + P["L_torso"] * 0.5 * _dir(psi_head)):
        rider_points += list(world(point))

    to_dyn = {}
    for plain, qty in zip(q, coords):
        to_dyn[plain] = qty.symbol
    for plain, qty in zip(u, speeds):
        to_dyn[plain] = qty.symbol

    def dyn(exprs):
        return [sm.sympify(x).xreplace(to_dyn) for x in exprs]

    outputs = [
        Output("tyres", "per tyre (rear, then front): Fz [N], Fx [N], kinematic kappa [-], "
               "radial deflection [m], Vx along the road [m/s], Vsx [m/s], transient kappa' [-]",
               dyn(tyre_out),
               [f"{w}_{k}" for w in ("rear", "front")
                for k in ("fz", "fx", "kappa", "deflection", "vx", "vsx", "kappa_t")], (2, 7)),
        Output("points", "road frame: combined centre of mass x, z; rear hub x, z; front hub "
               "x, z; sensor x, z [m]; total mass [kg]",
               dyn(points),
               ["com_x", "com_z", "rear_hub_x", "rear_hub_z", "front_hub_x", "front_hub_z",
                "sensor_x", "sensor_z", "total_mass"], (9,)),
        Output("sensor", "sensor acceleration in frame axes = rows . u' + bias: rows "
               "(x then z, 2 x n), then bias (2)",
               dyn(sensor_rows + sensor_bias),
               [f"row_x_{c.name}" for c in coords] + [f"row_z_{c.name}" for c in coords]
               + ["bias_x", "bias_z"], (2 * n + 2,)),
        Output("brakes", "front and rear brake torque on the wheel [N m] (positive against "
               "forward rolling), front and rear pad clamp force [N]",
               dyn([T_F, T_R, p_front * P["A_piston"], p_rear * P["A_piston"]]),
               ["front_torque", "rear_torque", "front_clamp", "rear_clamp"], (4,)),
        Output("rider_points", "road frame x, z of seat, hip, lumbar, shoulder, elbow, wrist, "
               "grip, knee, ankle, ball of foot, head", dyn(rider_points),
               [f"{pname}_{axis_name}" for pname in
                ("seat", "hip", "lumbar", "shoulder", "elbow", "wrist", "grip", "knee",
                 "ankle", "ball", "head") for axis_name in ("x", "z")], (22,), "m"),
    ]

    omega_F = frame_rate + U["theta_F"]
    events = [
        Event("rear_contact", dyn([tyre["R"]["depth"]])[0],
              "rear tyre radial deflection [m]: falls through 0 at lift-off, rises at landing"),
        Event("front_lock", dyn([omega_F * P["R0"] - P["lock_ratio"] * sm.sqrt(
            tyre["F"]["vx"] ** 2 + sm.Float(1e-6))])[0],
              "front wheel circumferential speed minus lock_ratio x road speed [m/s]"),
        Event("nose_over", dyn([com[0] - world(hub_F)[0]])[0],
              "combined centre of mass x minus front hub x [m]: rises through 0 at nose-over"),
    ]

    idx = [c.name for c in coords]
    return ModelSpec(
        name=NAME,
        description=("In-plane front-suspension e-bike with a passive rider for braking "
                     "(Maier et al. 2017): 16 coordinates, 6 loop closures, 10 DOF"),
        parameters=params,
        coordinates=coords,
        speeds=speeds,
        inputs=inputs,
        holonomic=dyn(holonomic),
        holonomic_names=holonomic_names,
        nonholonomic=[],
        nonholonomic_names=[],
        dependent_coordinates=[idx.index(name) for name in dependent],
        dependent_speeds=[idx.index(name) for name in dependent],
        mass_matrix=sm.Matrix(n, n, dyn(list(M))),
        forcing=sm.Matrix(dyn(list(F))),
        energy=dyn([kinetic + potential])[0],
        extra_outputs=outputs,
        states=states,
        state_rates=dyn(state_rates),
        events=events,
        lookups=[Lookup(lk.name, lk.table, dyn([lk.argument])[0], lk.value, lk.slope, lk.unit,
                        lk.argument_unit, lk.doc) for lk in lookups],
        equilibrium=None,
        references=[
            "Maier, Gyorfi, Wrede, Kasper (2017) Design and validation of a multi-body model "
            "of a front suspension bicycle and a passive rider for braking dynamics "
            "investigations, Multibody System Dynamics, doi:10.1007/s11044-017-9576-5",
            "de Leva (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters, "
            "J. Biomech. 29(9):1223-1230",
        ],
    )
