"""Transient longitudinal slip: a first-order slip state for use inside an ODE.

Sign convention (ISO-W, as MFeval/TNO): ``Vsx = Vx - Omega Re`` is the
longitudinal slip speed of the contact point, ``kappa = -Vsx / |Vx|``;
braking gives Vsx > 0, kappa < 0, a locked wheel kappa = -1 (Burckhardt's
braking slip is ``s = -kappa``). The relaxation length's PTX3 exponent, on
whose sign the sources disagree, follows MFeval/TNO too (see
MagicFormula.relaxation_length). The force is ``Fx = Fx0(kappa')`` of the lagging slip
kappa', the state, which obeys the single-contact-point model (Pacejka 2012,
ch. 7; the ``sigma dkappa'/dt + |Vx| kappa' = -Vsx`` form of
MFeval's implementation; not checked against the book)::

    sigma_eff dkappa'/dt + V(Vx) kappa' = -Vsx

with three changes that make it hold through lock-up and standstill:

1. ``V(Vx) = smooth_abs(Vx, v_low)`` replaces |Vx|: equal to |Vx| above
   ``v_low`` (default the file's VXLOW), never below ``v_low / 2``. Nothing
   divides by Vx, and at standstill the state relaxes towards the
   (then vanishing) kinematic slip instead of freezing.
2. ``sigma_eff = sigma(Fz) * r(kappa')`` with the secant ratio
   ``r = (Fx0(kappa') - SVx) / (Kxk (kappa' + SHx))``, which is 1 in the
   linear range and falls to mu_slide Fz / Kxk when sliding. The relaxation
   length thus varies with load (PTX1..3 in MF 5.2, Kxk/Cx in MF 6.x) and
   with slip, as the paper's MF-Tyre "non-linear" mode does, and the
   carcass deflection ``sigma_eff kappa' = (Fx - SVx) / Cx`` (Cx = Kxk/sigma)
   stays physical when the wheel locks. Without it a locked wheel stores
   kappa' = -1, i.e. a deflection of a whole relaxation length, and the
   bicycle springs back by decimetres when it stops. ``slip_dependent=False``
   gives the plain load-dependent model. ``sigma_eff`` is floored at
   ``sigma_min`` (default 1 mm), e.g. for a lifted wheel where Fz = 0.
3. Below ``v_low`` the force sees ``kappa' - c w(Vx) Vsx / v_low`` with
   ``w = (1 + cos(pi |Vx| / v_low)) / 2`` (0 above v_low): the artificial
   low-speed damping of Pacejka 2012 ch. 7 (as public MF 5.2/6.2 codes write it:
   ``- k_Vlow Vsx / C_Fkappa`` with k_Vlow = k_Vlow0 w; here
   k_Vlow0 = c Kxk / v_low), which damps the tyre-spring oscillation of a
   stopped wheel. ``low_speed_damping`` is c (default 1).

A tyre whose file has no relaxation data (sigma(FNOMIN) = 0, e.g. PTX1..3 =
0 in the Goodyear file) falls back to the kinematic slip
``-Vsx / smooth_abs(Vx, v_low)``: ``kinematic`` is True, the state is
unused and its rate is 0.
"""
from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ._checks import finite, positive_scalar
from .magic_formula import MagicFormula, smooth_abs

__all__ = ["TransientSlip", "kinematic_slip", "slip_velocity", "low_speed_weight",
           "SECANT_MIN"]

SECANT_MIN = 1e-3  # floor of the secant ratio r (keeps sigma_eff > 0 for any MF shape)


def slip_velocity(vx, omega, effective_radius):
    """The longitudinal slip speed of the contact point, Vsx = Vx - Omega Re (ISO-W).

    Parameters
    ----------
    vx : float or array_like
        Forward speed of the wheel centre [m/s].
    omega : float or array_like
        Wheel spin rate [rad/s], positive rolling forward.
    effective_radius : float or array_like
        Effective rolling radius Re [m].

    Returns
    -------
    float or numpy.ndarray
        Vsx [m/s], > 0 when braking.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the argument that is not finite.
    """
    return finite("vx", vx) - finite("omega", omega) * finite("effective_radius", effective_radius)


def kinematic_slip(vx, vsx, v_low):
    """The steady-state slip -Vsx / smooth_abs(Vx, v_low).

    -Vsx / |Vx| above ``v_low``; finite (and 0 for a stopped, locked wheel)
    below it.

    Parameters
    ----------
    vx : float or array_like
        Forward speed [m/s].
    vsx : float or array_like
        Slip speed [m/s] (:func:`slip_velocity`).
    v_low : float
        Speed [m/s], > 0, below which |Vx| is smoothed.

    Returns
    -------
    float or numpy.ndarray
        kappa (dimensionless; -1 a locked wheel at speed).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the argument that is not finite, or ``v_low`` not positive.
    """
    v_low = positive_scalar("v_low", v_low, "m/s")
    return -finite("vsx", vsx) / smooth_abs(finite("vx", vx), v_low)


def low_speed_weight(vx, v_low):
    """The blend of the low-speed damping term, w = (1 + cos(pi |Vx| / v_low)) / 2
    below ``v_low``, 0 above (Pacejka 2012 ch. 7).

    Parameters
    ----------
    vx : float or array_like
        Forward speed [m/s].
    v_low : float
        Speed [m/s] where the damping fades out.

    Returns
    -------
    numpy.ndarray
        w in [0, 1] (dimensionless).
    """
    a = np.abs(vx)
    return np.where(a < v_low, 0.5 * (1.0 + np.cos(np.pi * np.minimum(a / v_low, 1.0))), 0.0)


class TransientSlip:
    """The transient-slip state of one tyre (see the module docstring).

    In an ODE, carry ``kappa_t`` (kappa') as a state, start it at
    :meth:`steady_state`, integrate :meth:`rate` and take the force from
    :meth:`fx`. Everything broadcasts over numpy arrays.

    Parameters
    ----------
    tyre : ~bikemodels.tyre.magic_formula.MagicFormula
        The tyre.
    v_low : float, optional
        Speed [m/s] below which |Vx| is smoothed and the low-speed damping
        acts; default the file's VXLOW (1 m/s if it is 0).
    sigma_min : float, optional
        Floor of the effective relaxation length [m].
    low_speed_damping : float, optional
        Factor c of the low-speed damping, >= 0 (0 turns it off).
    slip_dependent : bool, optional
        Scale the relaxation length by the secant ratio (True) or use the
        plain load-dependent length.
    pressure : float, optional
        Inflation pressure [Pa] for the pressure terms; default the file's
        nominal one.

    Attributes
    ----------
    kinematic : bool
        True when the tyre has no relaxation data: the slip is then the
        kinematic one and the state is unused.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``tyre``, ``v_low``, ``sigma_min`` or ``low_speed_damping`` when
        it is not valid.
    """

    def __init__(self, tyre: MagicFormula, v_low=None, sigma_min=1e-3, low_speed_damping=1.0,
                 slip_dependent=True, pressure=None):
        if not isinstance(tyre, MagicFormula):
            raise ParameterError("tyre", "must be a MagicFormula")
        self.tyre = tyre
        self.pressure = pressure
        if v_low is None:
            v_low = tyre.coefficients["VXLOW"] or 1.0
        self.v_low = positive_scalar("v_low", v_low, "m/s")
        self.sigma_min = positive_scalar("sigma_min", sigma_min, "m")
        self.low_speed_damping = float(low_speed_damping)
        if not (np.isfinite(self.low_speed_damping) and self.low_speed_damping >= 0.0):
            raise ParameterError("low_speed_damping", "must be finite and >= 0")
        self.slip_dependent = bool(slip_dependent)
        sigma_nominal = float(tyre.relaxation_length(tyre.coefficients["FNOMIN"], pressure))
        self.kinematic = not sigma_nominal > 0.0

    def steady_state(self, vx, vsx):
        """The state's equilibrium, the kinematic slip: a start value.

        Parameters
        ----------
        vx, vsx : float or array_like
            Forward speed and slip speed [m/s].

        Returns
        -------
        float or numpy.ndarray
            kappa' (dimensionless).

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the argument that is not finite.
        """
        return kinematic_slip(vx, vsx, self.v_low)

    def relaxation_length(self, kappa_t, fz):
        """The effective relaxation length sigma_eff.

        sigma(Fz) of the file (MF 5.2 PTX1..3, MF 6.x Kxk / Cx) times the secant
        ratio when slip dependent, floored at ``sigma_min``.

        Parameters
        ----------
        kappa_t : float or array_like
            The slip state kappa'.
        fz : float or array_like
            Vertical load [N] (negative values count as 0).

        Returns
        -------
        numpy.ndarray
            sigma_eff [m].

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the argument that is not finite.
        """
        kappa_t = finite("kappa_t", kappa_t)
        fz = np.maximum(finite("fz", fz), 0.0)
        sigma = self.tyre.relaxation_length(fz, self.pressure)
        if self.slip_dependent:
            sigma = sigma * self._secant_ratio(kappa_t, fz)
        return np.maximum(sigma, self.sigma_min)

    def rate(self, kappa_t, vx, vsx, fz):
        """The state's rate, d kappa'/dt = (-Vsx - V(Vx) kappa') / sigma_eff.

        Parameters
        ----------
        kappa_t : float or array_like
            The slip state kappa'.
        vx, vsx : float or array_like
            Forward speed and slip speed [m/s].
        fz : float or array_like
            Vertical load [N].

        Returns
        -------
        numpy.ndarray
            d kappa'/dt [1/s]; 0 for a kinematic tyre.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the argument that is not finite, or ``vx`` when the rate
            overflows (speeds beyond 1e300 m/s).
        """
        kappa_t = finite("kappa_t", kappa_t)
        vx, vsx = finite("vx", vx), finite("vsx", vsx)
        if self.kinematic:
            return np.zeros(np.broadcast(kappa_t, vx, vsx, np.asarray(fz)).shape)
        speed = smooth_abs(vx, self.v_low)
        with np.errstate(all="ignore"):
            rate = (-vsx - speed * kappa_t) / self.relaxation_length(kappa_t, fz)
        if not np.all(np.isfinite(rate)):
            raise ParameterError("vx", "the slip rate (-Vsx - |Vx| kappa') / sigma overflows: "
                                       "speeds beyond 1e300 m/s describe no rolling wheel")
        return rate

    def effective_slip(self, kappa_t, vx, vsx):
        """The slip the Magic Formula sees.

        kappa' plus the low-speed damping term, or the kinematic slip if the tyre
        has no relaxation data.

        Parameters
        ----------
        kappa_t : float or array_like
            The slip state kappa'.
        vx, vsx : float or array_like
            Forward speed and slip speed [m/s].

        Returns
        -------
        float or numpy.ndarray
            kappa (dimensionless).

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the argument that is not finite.
        """
        vx, vsx = finite("vx", vx), finite("vsx", vsx)
        if self.kinematic:
            return kinematic_slip(vx, vsx, self.v_low)
        damping = self.low_speed_damping * low_speed_weight(vx, self.v_low) * vsx / self.v_low
        return finite("kappa_t", kappa_t) - damping

    def fx(self, kappa_t, vx, vsx, fz, lmux=None):
        """The longitudinal force for the state kappa' (:meth:`effective_slip` into
        the pure-slip Magic Formula).

        Parameters
        ----------
        kappa_t : float or array_like
            The slip state kappa'.
        vx, vsx : float or array_like
            Forward speed and slip speed [m/s].
        fz : float or array_like
            Vertical load [N].
        lmux : float or array_like, optional
            Friction scaling LMUX (road grip); default the file's.

        Returns
        -------
        numpy.ndarray
            Fx [N] (ISO-W: negative when braking).

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the argument that is not finite or out of range.
        """
        kappa = self.effective_slip(kappa_t, vx, vsx)
        return self.tyre.fx0(kappa, fz, pressure=self.pressure, lmux=lmux, vx=vx)

    def _secant_ratio(self, kappa_t, fz):
        t = self.tyre.terms(kappa_t, fz, pressure=self.pressure)
        x = kappa_t + t.shx
        usable = (np.abs(x) > 1e-9) & (t.kxk > 0.0)
        safe_x = np.where(usable, x, 1.0)
        safe_k = np.where(usable, t.kxk, 1.0)
        ratio = np.where(usable, (t.fx0 - t.svx) / (safe_k * safe_x), 1.0)
        return np.maximum(ratio, SECANT_MIN)
