"""Front-wheel lock-up by hand: the spin-down of one wheel, not the multibody model.

Two rigid bodies on a level road: the braked front wheel (spin inertia
I_F) and the rest of the bike and rider as one mass m (the rear wheel's
spin inertia added as I_R / R0^2):

    m_eff v' = Fx
    I_F w'   = -T(p, w) - Fx R - My
    sigma_eff k' = -(v - w R) - V k

with the pad law T = 2 mu_pad p A r_eff (2/pi) atan(w r_eff / v_char)
under the ramp p(t) = min(rate t, level); the front tyre's MF 5.2 pure
longitudinal force Fx0(k, Fz) (written out here from its coefficients,
Pacejka 2012 eqs. 4.E9-4.E18, no shifts) at the load the deceleration
transfers quasi-statically, Fz = N_f + m h (-v') / L (rigid bike, static
COM height h and wheelbase L); the loaded radius R = R0 - Fz / k_tyre; the
rolling resistance moment My = QSY1 R0 Fz; the relaxation length
sigma = PTX1 R0 Fz / FNOMIN times the secant ratio Fx0(k) / (Kxk k) (the
tyre library's slip-dependent relaxation, bikemodels.tyre.transient) and
V = sqrt(v^2 + v_low^2). No fork, no pitch, no rider.
Lock-up: the wheel turning below ``lock_ratio`` of the road speed.
"""
import math

import numpy as np
from scipy.integrate import solve_ivp


def _fx0(v, kappa, fz):
    """MF 5.2 Fx0 [N] and the slip stiffness Kxk [N] (no shifts, no camber)."""
    fz0 = v["FNOMIN"]
    dfz = (fz - fz0) / fz0
    c = v["PCX1"] * v["LCX"]
    d = (v["PDX1"] + v["PDX2"] * dfz) * v["LMUX"] * fz
    e = (v["PEX1"] + v["PEX2"] * dfz) * v["LEX"]
    k = fz * (v["PKX1"] + v["PKX2"] * dfz) * math.exp(v["PKX3"] * dfz) * v["LKX"]
    b = k / (c * d)
    bk = b * kappa
    return d * math.sin(c * math.atan(bk - e * (bk - math.atan(bk)))), k


def lockup_time(model, speed, rate, level):
    """Lock-up time [s] of ``model``'s front wheel braked from ``speed``
    [m/s] with the pressure ramp ``rate`` [Pa/s] to ``level`` [Pa]: from
    the model's parameters and static equilibrium only."""
    v = dict(model.parameters.values, **model.parameters.tyre("front"))
    eq = model.static_equilibrium()
    mass = eq.total_mass
    m_eff = mass + v["I_wheel_R"] / v["R0"] ** 2
    static_front = eq.wheel_loads[1]
    transfer = mass * eq.com_height / eq.wheelbase

    def front_tyre(kappa):
        """(Fx, Fz, Kxk): Fz and Fx depend on each other through the deceleration."""
        fz = static_front
        for _ in range(30):
            fx, kxk = _fx0(v, kappa, fz)
            new = static_front + transfer * (-fx / m_eff)
            if abs(new - fz) < 1e-9:
                break
            fz = new
        return fx, fz, kxk

    def rhs(t, y):
        speed_now, omega, kappa = y
        fx, fz, kxk = front_tyre(kappa)
        radius = v["R0"] - fz / v["k_tyre"]
        pressure = min(rate * t, level)
        torque = (2 * v["mu_pad"] * pressure * v["A_piston"] * v["r_brake_F"] * 2 / math.pi
                  * math.atan(omega * v["r_brake_F"] / v["v_char"]))
        rolling = v["QSY1"] * v["R0"] * fz
        eps = 1e-4
        secant = (fx * kappa + kxk * eps ** 2) / (kxk * (kappa ** 2 + eps ** 2))
        sigma = math.hypot(v["PTX1"] * v["R0"] * fz / v["FNOMIN"] * secant, v["sigma_min"])
        slip_speed = speed_now - omega * radius
        return [fx / m_eff, (-torque - fx * radius - rolling) / v["I_wheel_F"],
                (-slip_speed - math.hypot(speed_now, v["v_low"]) * kappa) / sigma]

    def locked(t, y):
        return y[1] * v["R0"] - v["lock_ratio"] * y[0]

    locked.terminal, locked.direction = True, -1
    radius0 = v["R0"] - static_front / v["k_tyre"]
    sol = solve_ivp(rhs, (0.0, 2.0), [speed, speed / radius0, 0.0], method="LSODA",
                    events=locked, rtol=1e-8, atol=[1e-8, 1e-6, 1e-10])
    if not sol.t_events[0].size:
        raise AssertionError("the hand model's front wheel did not lock")
    return float(sol.t_events[0][0])
