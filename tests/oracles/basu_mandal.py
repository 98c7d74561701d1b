"""Basu-Mandal, Chatterjee & Papadopoulos (2007) Table 1, in our coordinates.

Basu-Mandal et al. (2007), 'Hands-free circular motions of a benchmark
bicycle', Proc. R. Soc. A 463:1983-2003, Table 1, give one state of the
benchmark bicycle (Meijaard et al. 2007 parameters, knife-edge wheels) in
their own coordinates and the accelerations their equations produce. The
numbers are transcribed in ``tests/data/published/whipple.md`` and in
DynamicistToolKit (``dtk/bicycle.py``: basu_table_one_input/output).

Their coordinates (learnt from DynamicistToolKit's basu_to_moore_input /
moore_to_basu, which map them to Moore's (2012) coordinates; Moore's
frames are ours except that his rear-frame pitch is measured to the steer
axis, so his pitch is ours plus the steer axis tilt ``lam``; cross-checked
with SymBRiM's tests/test_bicycle/test_whipple_bicycle.py):

* ground axes X backward, Y right, Z up: (X, Y, Z) = (-x, y, -z) in our
  ground frame (x forward, y right, z down): a half turn about y;
* (x, y, z) locate the REAR WHEEL CENTRE (not the contact point);
* theta: yaw about their Z (up), so theta = -yaw;
* psi: lean measured from the horizontal (psi = pi/2 upright), tipping to
  the right as psi decreases: psi = pi/2 - roll;
* phi: rear-frame pitch, with phi = pi when the rear frame is in our
  reference attitude, increasing nose-up: phi = pi - pitch;
* psif: steer, positive to the left: psif = -steer;
* betar, betaf: wheel rotations relative to the rear / front frame, with
  their axle pointing left: betar = -theta_R, betaf = -theta_F.

Their state satisfies the constraints only to the published digits, so
:func:`state_from_basu` maps the *independent* quantities (rear wheel centre
x, y; theta, psi, psif, betar, betaf; and the rates psid, psifd, betard)
and lets the reference model compute our dependent coordinate (pitch, with
z = 0) and dependent speeds. :func:`basu_from_state` maps a full state of
ours back, so the remaining published numbers (z, phi, xd, yd, zd, thetad,
phid, betafd) serve as a consistency check of the mapping.
"""
from __future__ import annotations

import math
from decimal import Decimal

import numpy as np

# Table 1 of Basu-Mandal et al. (2007), exactly as published (strings, so the
# number of significant digits given is known).
TABLE1_INPUT = {
    "x": "0.0", "y": "0.0", "z": "0.2440472102925", "theta": "0.0",
    "psi": "0.9501292851472", "phi": "3.1257073014894", "psif": "0.2311385135743",
    "betar": "0.0", "betaf": "0.0",
    "xd": "-2.8069345714545", "yd": "-0.1480982396001", "zd": "0.1058778746261",
    "thetad": "0.7830033527065", "psid": "0.6068425835418", "phid": "-0.0119185528069",
    "psifd": "0.4859824687093", "betard": "8.912989661489", "betafd": "8.0133620584155",
}
TABLE1_OUTPUT = {
    "xdd": "-0.5041626315047", "ydd": "-0.3449706619454", "zdd": "-1.460452833298",
    "thetadd": "0.8353281706379", "psidd": "-7.8555281128244", "phidd": "0.1205543897884",
    "psifdd": "-4.6198904039403", "betardd": "1.8472554144217", "betafdd": "2.454807290455",
}
COORDINATES = ["x", "y", "z", "theta", "psi", "phi", "psif", "betar", "betaf"]
ACCELERATIONS = [name + "dd" for name in COORDINATES]


def value(table, name) -> float:
    return float(table[name])


def last_digit_unit(text: str) -> float:
    """Size of one unit in the last published decimal place of ``text``."""
    return float(Decimal(1).scaleb(Decimal(text).as_tuple().exponent))


def significant_digits(text: str) -> int:
    """Number of significant digits published in ``text`` (0 for zero)."""
    d = Decimal(text)
    if d == 0:
        return 0
    return len(d.as_tuple().digits)


def agreeing_digits(computed: float, published: str) -> float:
    """Significant digits of ``published`` that ``computed`` reproduces.

    ``-log10(|computed - published| / |published|)``, capped at the number
    of digits published (inf for an exact match is capped too).
    """
    ref = float(published)
    n = significant_digits(published)
    if ref == 0:
        return float(n) if computed == 0 else -math.log10(abs(computed))
    err = abs(computed - ref) / abs(ref)
    return float(n) if err == 0 else min(float(n), -math.log10(err))


def _p(model, p, name):
    return float(p[model.parameter_index(name)])


def _rear_centre_offset(model, p):
    """(k, rcR): rear centre = contact - rcR * down - k * (leaned frame z)."""
    rR, rcR = _p(model, p, "rR"), _p(model, p, "rcR")
    return rR - rcR, rcR


def state_from_basu(model, p, basu=None):
    """Our full ``(q, u)`` from Basu-Mandal's state (dict of floats or strings).

    Maps the independent quantities and completes the state with the
    reference model (``project_coordinates`` then ``dependent_speeds``).
    """
    basu = {k: float(v) for k, v in (basu or TABLE1_INPUT).items()}
    k, _ = _rear_centre_offset(model, p)
    yaw = -basu["theta"]
    roll = math.pi / 2 - basu["psi"]
    # Their (X, Y) rear wheel centre -> our centre (x, y) = (-X, Y); the
    # contact is k sin(roll) to the left of the centre, along heading y.
    cx, cy = -basu["x"], basu["y"]
    x = cx + k * math.sin(roll) * math.sin(yaw)
    y = cy - k * math.sin(roll) * math.cos(yaw)
    q = np.array([x, y, 0.0, yaw, roll, math.pi - basu["phi"], -basu["betar"],
                  -basu["psif"], -basu["betaf"]])
    q = model.project_coordinates(q, p)
    u_full = np.zeros(model.n_u)
    names = model.coordinate_names
    u_full[names.index("roll")] = -basu["psid"]
    u_full[names.index("theta_R")] = -basu["betard"]
    u_full[names.index("steer")] = -basu["psifd"]
    u = model.dependent_speeds(q, u_full[model.ind_u], p)
    return q, u


def _centre_kinematics(model, q, u, udot, p):
    """Rear wheel centre position, velocity, acceleration in OUR ground axes."""
    names = model.coordinate_names
    ix, iy, iz, iyaw, iroll = (names.index(n) for n in ("x", "y", "z", "yaw", "roll"))
    k, rcR = _rear_centre_offset(model, p)
    yaw, roll = q[iyaw], q[iroll]
    wy, wr = u[iyaw], u[iroll]
    ay, ar = (0.0, 0.0) if udot is None else (udot[iyaw], udot[iroll])
    # Horizontal part as a complex number x + i y: contact + i k sin(roll) e^{i yaw}.
    e = complex(math.cos(yaw), math.sin(yaw))
    s, c = math.sin(roll), math.cos(roll)
    w0 = 1j * k * s * e
    w1 = 1j * k * (c * wr + 1j * s * wy) * e
    w2 = 1j * k * (-s * wr**2 + c * ar + 2j * c * wr * wy + 1j * s * ay - s * wy**2) * e
    pos = np.array([q[ix] + w0.real, q[iy] + w0.imag, q[iz] - rcR - k * c])
    vel = np.array([u[ix] + w1.real, u[iy] + w1.imag, u[iz] + k * s * wr])
    acc = None
    if udot is not None:
        acc = np.array([udot[ix] + w2.real, udot[iy] + w2.imag,
                        udot[iz] + k * (c * wr**2 + s * ar)])
    return pos, vel, acc


def basu_from_state(model, q, u, p, udot=None):
    """Basu-Mandal's coordinates, rates (and accelerations if ``udot``)."""
    names = model.coordinate_names
    g = {n: i for i, n in enumerate(names)}
    pos, vel, acc = _centre_kinematics(model, q, u, udot, p)
    flip = np.array([-1.0, 1.0, -1.0])  # (X, Y, Z) = (-x, y, -z)
    out = {}
    for axis, pv, vv in zip("xyz", flip * pos, flip * vel):
        out[axis] = pv
        out[axis + "d"] = vv
    angles = {  # their name: (our name, sign, offset)
        "theta": ("yaw", -1.0, 0.0),
        "psi": ("roll", -1.0, math.pi / 2),
        "phi": ("pitch", -1.0, math.pi),
        "psif": ("steer", -1.0, 0.0),
        "betar": ("theta_R", -1.0, 0.0),
        "betaf": ("theta_F", -1.0, 0.0),
    }
    for theirs, (ours, sign, offset) in angles.items():
        out[theirs] = offset + sign * q[g[ours]]
        out[theirs + "d"] = sign * u[g[ours]]
    if udot is not None:
        for axis, av in zip("xyz", flip * acc):
            out[axis + "dd"] = av
        for theirs, (ours, sign, _) in angles.items():
            out[theirs + "dd"] = sign * udot[g[ours]]
    return out


# -- comparing a model with Table 1 -----------------------------------------
# Published inputs that are mapped: x, y, theta, betar, betaf (all exactly 0
# by the authors' choice, so not rounded) and these, rounded to the digits
# published. The others are checked as consequences (z, phi from our pitch;
# xd, yd, zd, thetad, phid, betafd from our dependent speeds); the mapped
# inputs themselves are not, since mapping them back is an exact inverse.
ROUNDED_INPUTS = ["psi", "psif", "psid", "betard", "psifd"]
CHECKED_INPUTS = ["z", "phi", "xd", "yd", "zd", "thetad", "phid", "betafd"]
MAX_RELATIVE_TOLERANCE = 1e-11


def report(name, computed, published, tol):
    return (f"{name}: computed {computed!r}, published {published}, "
            f"difference {computed - float(published):.3e} > tolerance {tol:.3e} "
            f"({agreeing_digits(computed, published):.2f} digits agree)")


class BasuCase:
    """A model, the benchmark parameters, our state at Table 1 completed by
    that model's constraints, and the per-quantity tolerances.

    ``model`` offers ``parameter_index``, ``coordinate_names``, ``n_u``,
    ``ind_u``, ``project_coordinates(q, p)``, ``dependent_speeds(q, u_ind, p)``
    and ``solve(q, u, p) -> (udot, lam)``: the symbolic reference model
    (tests/oracles/reference_model.py) or the compiled one.
    """

    def __init__(self, model, p):
        self.model = model
        self.p = np.asarray(p, dtype=float)  # knife edge: rcR = rcF = 0
        self.q, self.u = state_from_basu(self.model, self.p)
        self.udot, self.lam = self.model.solve(self.q, self.u, self.p)
        self.basu = basu_from_state(self.model, self.q, self.u, self.p, self.udot)
        self._tol = None

    def evaluate(self, basu_inputs):
        q, u = state_from_basu(self.model, self.p, basu_inputs)
        udot, _ = self.model.solve(q, u, self.p)
        return basu_from_state(self.model, q, u, self.p, udot)

    def tolerances(self):
        """Per published quantity: 0.5 ulp + propagated input rounding."""
        if self._tol is None:
            names = ACCELERATIONS + CHECKED_INPUTS
            published = {**TABLE1_INPUT, **TABLE1_OUTPUT}
            tol = {n: 0.5 * last_digit_unit(published[n])
                   + 8 * np.finfo(float).eps * abs(float(published[n])) for n in names}
            base = {k: float(v) for k, v in TABLE1_INPUT.items()}
            for name in ROUNDED_INPUTS:
                step = 1e-6 * max(1.0, abs(base[name]))
                plus, minus = dict(base), dict(base)
                plus[name] += step
                minus[name] -= step
                hi, lo = self.evaluate(plus), self.evaluate(minus)
                half_ulp = 0.5 * last_digit_unit(TABLE1_INPUT[name])
                for n in names:
                    tol[n] += abs((hi[n] - lo[n]) / (2 * step)) * half_ulp
            self._tol = tol
        return self._tol


def assert_matches(case, name, table):
    """``case``'s value of ``name`` equals the published ``table[name]`` within
    its tolerance (``TABLE1_INPUT`` for the state, ``TABLE1_OUTPUT`` for the
    accelerations)."""
    computed, published, tol = case.basu[name], table[name], case.tolerances()[name]
    assert abs(computed - float(published)) <= tol, report(name, computed, published, tol)
