"""Magic Formula longitudinal tyre, as sympy expressions for the code generator.

A model file builds its tyre forces from these functions so that the emitted
C evaluates the tyre inline, with no Python call per step. The equations are
those of ``bikemodels/tyre/magic_formula.py`` and ``transient.py`` (Pacejka
2012 eqs. 4.E1-4.E18; MF 5.2 / PAC2002 and MF 6.1 / 6.2; ISO-W signs), written
out again here because the runtime must not import sympy and this module
must not depend on the runtime (its hash stamps the generated code).
``tests/codegen/test_tyre_mf.py`` holds the two forms equal to 1e-12.

``coeffs`` maps TIR key names (``'PDX1'``, ``'LMUX'``, ``'FNOMIN'``, ...) to
sympy symbols or numbers. Absent scaling factors are 1 (LMUV 0), absent
polynomial terms 0, as in the runtime. Pass numbers for a fixed tyre (the
expression then folds them in) or symbols to keep them as parameters, e.g.
``coefficient_symbols(['LMUX'])`` to keep the grip knob free.
"""
from __future__ import annotations

import sympy as sm

A_MU = 10  # degressive friction factor constant, Pacejka 2012 after eq. 4.E8
EPS_X = sm.Float(1e-9)  # guard in Bx (Dx = 0 at Fz = 0)
SECANT_MIN = sm.Float(1e-3)  # floor of the secant ratio in the transient model

_SCALING = {"LFZO": 1, "LCX": 1, "LMUX": 1, "LEX": 1, "LKX": 1, "LHX": 1, "LVX": 1,
            "LMUV": 0, "LSGKP": 1, "LMY": 1}
_REQUIRED = ("FNOMIN", "PCX1", "PDX1", "PKX1")
_VERSIONS = ("5.2", "6.1", "6.2")


def coefficient_symbols(keys) -> dict:
    """Real sympy symbols named as the TIR keys, e.g. {'LMUX': LMUX}."""
    return {k.upper(): sm.Symbol(k.upper(), real=True) for k in keys}


def _get(coeffs, key):
    if key in coeffs and coeffs[key] is not None:
        return sm.sympify(coeffs[key])
    if key in _SCALING:
        return sm.Integer(_SCALING[key])
    if key in _REQUIRED or key in ("UNLOADED_RADIUS", "NOMPRES", "LONGVL",
                                   "LONGITUDINAL_STIFFNESS"):
        raise KeyError(f"tyre coefficient {key!r} is required here and missing from coeffs")
    return sm.Integer(0)


def _is_zero(value):
    """True for a number equal to 0 (a sympy Float(0.0) is not == 0 in sympy 1.14)."""
    return sm.sympify(value).is_zero is True


def _check_version(version):
    if version not in _VERSIONS:
        raise ValueError(f"version {version!r} is not one of {_VERSIONS}")


def smooth_abs(v, v_low):
    """|v| above v_low, (v^2 + v_low^2) / (2 v_low) below (as the runtime)."""
    a = sm.Abs(v)
    return sm.Piecewise((a, a >= v_low), ((a ** 2 + v_low ** 2) / (2 * v_low), True))


def _dfz(fz, c):
    fz0p = _get(c, "LFZO") * _get(c, "FNOMIN")
    return (fz - fz0p) / fz0p


def _dpi(c, version, pressure):
    if version == "5.2":
        if pressure is not None:
            raise ValueError("MF 5.2 has no inflation-pressure terms")
        return sm.Integer(0)
    if pressure is None and c.get("NOMPRES") is None:
        return sm.Integer(0)  # no pressure data: at the nominal pressure
    pressure = _default_pressure(c, pressure)
    p0 = _get(c, "NOMPRES")
    return (sm.sympify(pressure) - p0) / p0


def _default_pressure(c, pressure):
    """``pressure``, else the file's INFLPRES, else NOMPRES (as the runtime), else None."""
    if pressure is not None:
        return pressure
    for key in ("INFLPRES", "NOMPRES"):
        if c.get(key) is not None:
            return c[key]
    return None


def fx0_terms(kappa, fz, coeffs, version, pressure=None, gamma=0, lmux=None, vx=None,
              a_mu=A_MU) -> dict:
    """Fx0 and its terms {fx0, kxk, bx, cx, dx, ex, shx, svx, mux} (eqs. 4.E9-4.E18).

    ``pressure`` None means the file's INFLPRES, else NOMPRES (dpi = 0); ``lmux``
    overrides LMUX; ``vx`` is needed only when LMUV is not zero."""
    _check_version(version)
    c = {k.upper(): v for k, v in coeffs.items()}
    fz = sm.Max(sm.sympify(fz), 0)  # a lifted wheel carries no load
    kappa, gamma = sm.sympify(kappa), sm.sympify(gamma)
    dfz = _dfz(fz, c)
    dpi = _dpi(c, version, pressure)
    lmux = _get(c, "LMUX") if lmux is None else sm.sympify(lmux)
    lmuv = _get(c, "LMUV")
    if version == "5.2" or _is_zero(lmuv):
        lmux_star = lmux
    else:
        if vx is None:
            raise ValueError("vx is needed: LMUV != 0 makes friction depend on slip speed")
        lmux_star = lmux / (1 + lmuv * sm.Abs(kappa) * sm.Abs(vx) / _get(c, "LONGVL"))
    if version == "5.2":
        lmux_prime, pressure_mu = lmux_star, 1
    else:
        lmux_prime = a_mu * lmux_star / (1 + (a_mu - 1) * lmux_star)
        pressure_mu = 1 + _get(c, "PPX3") * dpi + _get(c, "PPX4") * dpi ** 2
    pressure_k = _pressure_k(c, version, dpi)
    cx = _get(c, "PCX1") * _get(c, "LCX")
    mux = ((_get(c, "PDX1") + _get(c, "PDX2") * dfz) * pressure_mu
           * (1 - _get(c, "PDX3") * gamma ** 2) * lmux_star)
    dx = mux * fz
    kxk = _kxk(fz, dfz, c, pressure_k)
    bx = kxk / (cx * dx + EPS_X)
    shx = (_get(c, "PHX1") + _get(c, "PHX2") * dfz) * _get(c, "LHX")
    svx = fz * (_get(c, "PVX1") + _get(c, "PVX2") * dfz) * _get(c, "LVX") * lmux_prime
    kx = kappa + shx
    ex = ((_get(c, "PEX1") + _get(c, "PEX2") * dfz + _get(c, "PEX3") * dfz ** 2)
          * (1 - _get(c, "PEX4") * sm.sign(kx)) * _get(c, "LEX"))
    ex = sm.Min(ex, 1)
    bk = bx * kx
    fx0 = dx * sm.sin(cx * sm.atan(bk - ex * (bk - sm.atan(bk)))) + svx
    return {"fx0": fx0, "kxk": kxk, "bx": bx, "cx": cx, "dx": dx, "ex": ex, "shx": shx,
            "svx": svx, "mux": mux}


def _pressure_k(c, version, dpi):
    if version == "5.2":
        return 1
    return 1 + _get(c, "PPX1") * dpi + _get(c, "PPX2") * dpi ** 2


def _kxk(fz, dfz, c, pressure_k):
    return (fz * (_get(c, "PKX1") + _get(c, "PKX2") * dfz) * sm.exp(_get(c, "PKX3") * dfz)
            * pressure_k * _get(c, "LKX"))


def fx0_expression(kappa, fz, coeffs, version, pressure=None, gamma=0, lmux=None, vx=None,
                   a_mu=A_MU):
    """Pure-slip longitudinal force Fx0 [N] (Pacejka 2012 eq. 4.E9)."""
    return fx0_terms(kappa, fz, coeffs, version, pressure, gamma, lmux, vx, a_mu)["fx0"]


def slip_stiffness_expression(fz, coeffs, version, pressure=None):
    """Kxk = dFx0/dkappa at kappa = -SHx [N] (eq. 4.E15)."""
    _check_version(version)
    c = {k.upper(): v for k, v in coeffs.items()}
    fz = sm.Max(sm.sympify(fz), 0)
    return _kxk(fz, _dfz(fz, c), c, _pressure_k(c, version, _dpi(c, version, pressure)))


def relaxation_length_expression(fz, coeffs, version, pressure=None):
    """sigma_kappa [m]. MF 5.2: Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz) LSGKP R0 / FNOMIN
    (MFeval/TNO sign of PTX3; Chrono uses +). MF 6.x: |Kxk / Cx| with
    Cx = LONGITUDINAL_STIFFNESS (1 + PCFX1 dfz + PCFX2 dfz^2)(1 + PCFX3 dpi)."""
    _check_version(version)
    c = {k.upper(): v for k, v in coeffs.items()}
    fz = sm.Max(sm.sympify(fz), 0)
    dfz = _dfz(fz, c)
    if version == "5.2":
        if pressure is not None:
            raise ValueError("MF 5.2 has no inflation-pressure terms")
        return (fz * (_get(c, "PTX1") + _get(c, "PTX2") * dfz) * sm.exp(-_get(c, "PTX3") * dfz)
                * _get(c, "LSGKP") * _get(c, "UNLOADED_RADIUS") / _get(c, "FNOMIN"))
    dpi = _dpi(c, version, pressure)
    carcass = (_get(c, "LONGITUDINAL_STIFFNESS") * (1 + _get(c, "PCFX1") * dfz
                                                   + _get(c, "PCFX2") * dfz ** 2)
               * (1 + _get(c, "PCFX3") * dpi))
    return sm.Abs(slip_stiffness_expression(fz, c, version, pressure) / carcass)


def my_expression(fz, vx, fx, coeffs, version, vr=None, pressure=None, gamma=0, v_low=1):
    """Rolling-resistance moment My [N m] (MFeval My.jl; 5.2: MF-Tyre manual,
    6.x: Besselink 2010 eq. A48), times vr / smooth_abs(vr, v_low) so that it
    follows the sign of the rolling speed vr = Omega Re (default vx) and
    vanishes smoothly for a stopped or locked wheel."""
    _check_version(version)
    c = {k.upper(): v for k, v in coeffs.items()}
    fz = sm.Max(sm.sympify(fz), 0)
    vx, fx, gamma = sm.sympify(vx), sm.sympify(fx), sm.sympify(gamma)
    vr = vx if vr is None else sm.sympify(vr)
    r0, fz0 = _get(c, "UNLOADED_RADIUS"), _get(c, "FNOMIN")
    speed = _get(c, "QSY1") + _get(c, "QSY2") * fx / fz0
    if not (_is_zero(_get(c, "QSY3")) and _is_zero(_get(c, "QSY4"))):
        v0 = _get(c, "LONGVL")
        speed = speed + _get(c, "QSY3") * sm.Abs(vx / v0) + _get(c, "QSY4") * (vx / v0) ** 4
    if version == "5.2":
        if pressure is not None:
            raise ValueError("MF 5.2 has no inflation-pressure terms")
        my = -r0 * fz * _get(c, "LMY") * speed
    else:
        qsy8 = _get(c, "QSY8")
        p_ratio = 1
        if not _is_zero(qsy8):
            p_ratio = sm.sympify(_default_pressure(c, pressure)) / _get(c, "NOMPRES")
        load = sm.Piecewise(((fz / fz0) ** _get(c, "QSY7"), fz > 0), (0, True))
        my = (-r0 * fz0 * _get(c, "LMY")
              * (speed + (_get(c, "QSY5") + _get(c, "QSY6") * fz / fz0) * gamma ** 2)
              * load * p_ratio ** qsy8)
    return my * vr / smooth_abs(vr, v_low)


def kinematic_slip_expression(vx, vsx, v_low):
    """-Vsx / smooth_abs(Vx, v_low): the slip of a tyre without relaxation."""
    return -sm.sympify(vsx) / smooth_abs(sm.sympify(vx), v_low)


def effective_slip_expression(kappa_t, vx, vsx, v_low, low_speed_damping=1):
    """kappa' - c w(Vx) Vsx / v_low, w = (1 + cos(pi |Vx| / v_low)) / 2 below
    v_low: the slip the Magic Formula sees (transient.TransientSlip)."""
    vx = sm.sympify(vx)
    a = sm.Abs(vx)
    w = sm.Piecewise(((1 + sm.cos(sm.pi * a / v_low)) / 2, a < v_low), (0, True))
    return sm.sympify(kappa_t) - low_speed_damping * w * sm.sympify(vsx) / v_low


def transient_slip_rate_expression(kappa_t, vx, vsx, fz, coeffs, version, v_low,
                                   sigma_min=sm.Float(1e-3), slip_dependent=True,
                                   pressure=None):
    """d kappa'/dt = (-Vsx - smooth_abs(Vx, v_low) kappa') / sigma_eff, with
    sigma_eff = max(sigma(Fz) r(kappa'), sigma_min) and the secant ratio
    r = max((Fx0(kappa') - SVx) / (Kxk (kappa' + SHx)), SECANT_MIN)."""
    kappa_t = sm.sympify(kappa_t)
    sigma = relaxation_length_expression(fz, coeffs, version, pressure)
    if slip_dependent:
        t = fx0_terms(kappa_t, fz, coeffs, version, pressure)
        x = kappa_t + t["shx"]
        ratio = sm.Piecewise(((t["fx0"] - t["svx"]) / (t["kxk"] * x),
                              (sm.Abs(x) > sm.Float(1e-9)) & (t["kxk"] > 0)), (1, True))
        sigma = sigma * sm.Max(ratio, SECANT_MIN)
    sigma_eff = sm.Max(sigma, sigma_min)
    return (-sm.sympify(vsx) - smooth_abs(sm.sympify(vx), v_low) * kappa_t) / sigma_eff
