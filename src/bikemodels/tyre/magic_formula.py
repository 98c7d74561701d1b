"""Magic Formula longitudinal force (pure slip), slip stiffness, relaxation
length and rolling-resistance moment, MF 5.2 (PAC2002) and MF 6.1/6.2.

Equations: Pacejka & Besselink, *Tire and Vehicle Dynamics*, 3rd ed. 2012,
eqs. 4.E1-4.E18, as implemented by MFeval (checked against MFeval.jl
``Fx0.jl`` and TyreDyn ``forces_mf6x.py``)::

    Fz0'  = LFZO FNOMIN                         dfz = (Fz - Fz0') / Fz0'        (4.E1, 4.E2a)
    dpi   = (p - NOMPRES) / NOMPRES             (MF 6.x only; 0 in MF 5.2)      (4.E2b)
    LMUX* = LMUX / (1 + LMUV Vs / LONGVL)       (MF 6.x; LMUV = 0 if absent)    (4.E7)
    LMUX' = A LMUX* / (1 + (A - 1) LMUX*)       (MF 6.x, A = 10; LMUX in 5.2)   (4.E8)
    kx    = kappa + SHx                                                         (4.E10)
    Cx    = PCX1 LCX                                                            (4.E11)
    Dx    = mux Fz                                                              (4.E12)
    mux   = (PDX1 + PDX2 dfz)(1 + PPX3 dpi + PPX4 dpi^2)(1 - PDX3 gamma^2) LMUX* (4.E13)
    Ex    = (PEX1 + PEX2 dfz + PEX3 dfz^2)(1 - PEX4 sgn kx) LEX,  Ex <= 1       (4.E14)
    Kxk   = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz)(1 + PPX1 dpi + PPX2 dpi^2) LKX   (4.E15)
    Bx    = Kxk / (Cx Dx + eps_x)                                               (4.E16)
    SHx   = (PHX1 + PHX2 dfz) LHX                                               (4.E17)
    SVx   = Fz (PVX1 + PVX2 dfz) LVX LMUX'                                      (4.E18)
    Fx0   = Dx sin(Cx atan(Bx kx - Ex (Bx kx - atan(Bx kx)))) + SVx              (4.E9)

MF 6.2 uses the MF 6.1 equations for the pure-slip Fx0 and its relaxation length.
A = 10 in LMUX' follows Pacejka 2012; MFeval uses A = 1 ("matches TNO"). It
matters only where LMUX != 1 and PVX1/PVX2 != 0; ``MagicFormula(props, a_mu=1)``
follows MFeval. Camber enters through PDX3 only (LGAX of PAC2002 is not used).
Not modelled: turn slip, combined slip, MFeval's low-speed reduction of SHx and
SVx below VXLOW (the transient model handles low speed) and its sign flip for
Vx < 0 (here the slip itself, -Vsx/|Vx|, carries the direction).

Sign convention ISO-W: ``kappa = -(Vx - Omega Re) / |Vx|``, braking gives
kappa < 0 and a negative (retarding) Fx; a locked wheel is kappa = -1.
Turn slip is not modelled (zeta1 = 1). A negative load is clipped to zero:
a lifted wheel carries no force.

Limits (a ParameterError naming the input beyond them, never a NaN out):
loads up to :data:`LOAD_LIMIT` x FNOMIN LFZO, slips |kappa| up to
:data:`SLIP_LIMIT`; dimensionless coefficients (P*, Q*, L* keys) up to
:data:`COEFFICIENT_LIMIT` in magnitude, the exponents PKX3 and PTX3 small
enough that exp(PKX3 dfz) stays finite at every allowed load; PKX1 LKX > 0
(else a braked wheel would push forward). A load where the file's load
polynomials give no friction (mux <= 0) or a negative slip stiffness is
refused naming ``fz``.

The same equations, as sympy expressions for the code generator, are in
``codegen/tyre_mf.py``; ``tests/codegen/test_tyre_mf.py`` holds the two equal.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from ..errors import FileFormatError, ParameterError
from ._checks import finite as _finite

__all__ = ["MagicFormula", "FxTerms", "longitudinal_coefficients", "smooth_abs",
           "A_MU", "EPS_X", "REQUIRED_KEYS", "SCALING_DEFAULTS", "ZERO_DEFAULT_KEYS",
           "EXPECTED_KEYS", "LOAD_LIMIT", "SLIP_LIMIT", "COEFFICIENT_LIMIT"]

A_MU = 10.0  # degressive friction factor constant, Pacejka 2012 after eq. 4.E8
EPS_X = 1e-9  # guard in Bx: keeps Bx finite at Fz = 0, where Dx = 0
REQUIRED_KEYS = ("FNOMIN", "PCX1", "PDX1", "PKX1")
SCALING_DEFAULTS = {"LFZO": 1.0, "LCX": 1.0, "LMUX": 1.0, "LEX": 1.0, "LKX": 1.0,
                    "LHX": 1.0, "LVX": 1.0, "LMUV": 0.0, "LSGKP": 1.0, "LMY": 1.0}
# Polynomial terms that are simply absent when a file does not fit them.
ZERO_DEFAULT_KEYS = (
    "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX2", "PKX3", "PHX1", "PHX2",
    "PVX1", "PVX2", "PPX1", "PPX2", "PPX3", "PPX4", "PTX1", "PTX2", "PTX3",
    "PCFX1", "PCFX2", "PCFX3", "QSY1", "QSY2", "QSY3", "QSY4", "QSY5", "QSY6",
    "QSY7", "QSY8",
)
# Needed only by some quantities; None when absent, an error when used.
OPTIONAL_KEYS = ("UNLOADED_RADIUS", "LONGVL", "VXLOW", "NOMPRES", "INFLPRES",
                 "LONGITUDINAL_STIFFNESS")
# Keys every complete MF-Tyre file of that version carries for the pure-slip
# longitudinal model (those of MF-Tyre's [SCALING_COEFFICIENTS] and
# [LONGITUDINAL_COEFFICIENTS] this model uses, and the rolling-resistance
# QSY1, QSY2). A file without some of them is most likely cut short: their
# defaults are used with a TyreFileWarning naming them (strict: an error).
_CORE_KEYS = ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX",
              "PCX1", "PDX1", "PDX2", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3",
              "PHX1", "PHX2", "PVX1", "PVX2", "QSY1", "QSY2")
EXPECTED_KEYS = {"5.2": _CORE_KEYS + ("PTX1", "PTX2", "PTX3"),
                 "6.1": _CORE_KEYS + ("PPX1", "PPX2", "PPX3", "PPX4"),
                 "6.2": _CORE_KEYS + ("PPX1", "PPX2", "PPX3", "PPX4")}

LOAD_LIMIT = 100.0  # largest load, in units of FNOMIN LFZO: far beyond any fitted range
SLIP_LIMIT = 1000.0  # largest |kappa| (ISO-W: -1 is a locked wheel)
COEFFICIENT_LIMIT = 1e6  # largest |value| of a dimensionless coefficient (P*, Q*, L* keys)
_EXP_LIMIT = 700.0  # exp(700) ~ 1e304: the largest exponent kept finite with room to spare


def defaulted_keys(props) -> tuple:
    """The keys of :data:`EXPECTED_KEYS` (for the file's version) that the
    file lacks, so that the model uses their defaults.

    Parameters
    ----------
    props : TyreProperties
        A parsed .tir file.

    Returns
    -------
    tuple of str
        The missing keys, in EXPECTED_KEYS' order.
    """
    return tuple(k for k in EXPECTED_KEYS[props.version] if not props.has(k))


def longitudinal_coefficients(props) -> dict:
    """The coefficients the longitudinal model uses, from a TyreProperties:
    scaling factors default to 1 (LMUV to 0), absent polynomial terms to 0;
    FNOMIN, PCX1, PDX1 and PKX1 are required.

    Parameters
    ----------
    props : TyreProperties
        A parsed .tir file (SI units).

    Returns
    -------
    dict
        TIR key -> float (None for an absent optional key such as NOMPRES).

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming a required key that is missing.
    ~bikemodels.errors.FileFormatError
        Naming the line and key of a value that is empty or not a number.
    """
    c = {}
    for key in REQUIRED_KEYS:
        c[key] = props.number(key)
    for key, default in SCALING_DEFAULTS.items():
        c[key] = props.number(key, default)
    for key in ZERO_DEFAULT_KEYS:
        c[key] = props.number(key, 0.0)
    for key in OPTIONAL_KEYS:
        c[key] = props.number(key, None)
    # IP and IP_NOM: the PAC2002 [TIRE_CONDITIONS] names of the pressures.
    if c["INFLPRES"] is None:
        c["INFLPRES"] = props.number("IP", None)
    if c["NOMPRES"] is None:
        c["NOMPRES"] = props.number("IP_NOM", None)
    return c


class FxTerms:
    """The intermediate terms of Fx0 (arrays broadcast over kappa and Fz)."""

    __slots__ = ("fx0", "kxk", "bx", "cx", "dx", "ex", "shx", "svx", "mux", "dfz")

    def __init__(self, **values):
        for name in self.__slots__:
            setattr(self, name, values[name])


def smooth_abs(v, v_low):
    """|v| above ``v_low``, below it the parabola (v^2 + v_low^2) / (2 v_low):
    continuous with its slope at |v| = v_low and never below v_low / 2, so
    that it can divide. Used for low-speed slip and the sign of My.

    Parameters
    ----------
    v : float or array_like
        A speed [m/s].
    v_low : float
        Where the parabola takes over [m/s], positive.

    Returns
    -------
    numpy.ndarray
        The smoothed |v| [m/s].
    """
    a = np.abs(v)
    with np.errstate(over="ignore"):  # the parabola overflows only where it is not used
        return np.where(a >= v_low, a, (a * a + v_low * v_low) / (2.0 * v_low))


class MagicFormula:
    """Longitudinal Magic Formula of one tyre.

    ``MagicFormula(props)`` takes a parsed .tir (:func:`~bikemodels.tyre.read_tir`);
    ``MagicFormula.from_coefficients(coeffs, version)`` a plain mapping of TIR
    key names. ``scaling`` overrides scaling factors (``{'LMUX': 0.5}``), as
    :meth:`with_scaling` does.

    Parameters
    ----------
    props : TyreProperties
        A parsed .tir file of MF 5.2, 6.1 or 6.2.
    scaling : dict, optional
        Scaling factor name -> value (finite, positive).
    a_mu : float, optional
        A of LMUX' (eq. 4.E8): 10 as Pacejka 2012, 1 as MFeval.
    strict : bool, optional
        Refuse a file that lacks coefficients of its version instead of
        warning (TyreFileWarning) and using their defaults.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the coefficient that is missing, out of range or describes no
        tyre at the nominal load, or the scaling factor not known or not
        positive (with the file and line where the value came from).
    """

    def __init__(self, props, scaling=None, a_mu=A_MU, strict=False):
        self.props = props
        self.version = props.version
        self.defaulted = defaulted_keys(props)
        if self.defaulted:
            _report_defaults(props, self.defaulted, strict)
        try:
            self.coefficients = longitudinal_coefficients(props)
            self.a_mu = float(a_mu)
            if scaling:
                self.coefficients.update(_checked_scaling(scaling))
            _check_coefficients(self.coefficients, self.version)
        except ParameterError as exc:  # say where the value came from
            raise _located(props, exc) from None

    @classmethod
    def from_coefficients(cls, coefficients, version, a_mu=A_MU):
        """A MagicFormula from a plain mapping of TIR key names (no file):
        scaling factors default to 1, polynomial terms to 0.

        Parameters
        ----------
        coefficients : dict
            TIR key (any case) -> value in SI units; FNOMIN, PCX1, PDX1 and
            PKX1 are required.
        version : {"5.2", "6.1", "6.2"}
            The Magic Formula version.
        a_mu : float, optional
            A of LMUX' (eq. 4.E8).

        Returns
        -------
        MagicFormula

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``version``, an unknown or missing coefficient, or one out
            of range.
        """
        if version not in ("5.2", "6.1", "6.2"):
            raise ParameterError("version", f"{version!r} is not '5.2', '6.1' or '6.2'")
        self = cls.__new__(cls)
        self.props, self.version, self.a_mu = None, version, float(a_mu)
        self.defaulted = ()
        c = dict(SCALING_DEFAULTS)
        c.update({k: 0.0 for k in ZERO_DEFAULT_KEYS})
        c.update({k: None for k in OPTIONAL_KEYS})
        for key, value in coefficients.items():
            key = key.upper()
            if key not in c and key not in REQUIRED_KEYS:
                raise ParameterError(key, "not a coefficient of the longitudinal model")
            c[key] = None if value is None else float(value)
        missing = [k for k in REQUIRED_KEYS if c.get(k) is None]
        if missing:
            raise ParameterError(missing[0], "required Magic Formula coefficient is missing")
        _check_coefficients(c, version)
        self.coefficients = c
        return self

    def with_scaling(self, **factors) -> "MagicFormula":
        """A copy with some scaling factors replaced, e.g. ``LMUX=0.4``.

        Parameters
        ----------
        **factors : float
            Scaling factor name (LMUX, LKX, ...) -> value, finite and positive.

        Returns
        -------
        MagicFormula

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming a factor not known or not positive.
        """
        return self.with_coefficients(**_checked_scaling(factors))

    def with_coefficients(self, **values) -> "MagicFormula":
        """A copy with some coefficients (TIR key names) replaced.

        Parameters
        ----------
        **values : float or None
            Coefficient (any case) -> value in SI units.

        Returns
        -------
        MagicFormula

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming a key that is not a coefficient of the longitudinal model,
            or a value out of range.
        """
        other = MagicFormula.__new__(MagicFormula)
        other.props, other.version, other.a_mu = self.props, self.version, self.a_mu
        other.defaulted = self.defaulted
        other.coefficients = dict(self.coefficients)
        changed = {}
        for key, value in values.items():
            key = key.upper()
            if key not in other.coefficients:
                raise ParameterError(key, "not a coefficient of the longitudinal model")
            changed[key] = None if value is None else float(value)
        other.coefficients.update(changed)
        _check_coefficients(other.coefficients, other.version, changed)
        return other

    # ------------------------------------------------------------------ Fx
    def fx0(self, kappa, fz, pressure=None, lmux=None, gamma=0.0, vx=None):
        """Pure-slip longitudinal force Fx0 [N] (eq. 4.E9), broadcast over
        ``kappa`` [-] and ``fz`` [N]. ``lmux`` overrides LMUX (the grip knob),
        ``pressure`` [Pa] is used by MF 6.x (default INFLPRES, else NOMPRES),
        ``gamma`` is camber [rad], ``vx`` [m/s] is needed only if LMUV != 0.

        Parameters
        ----------
        kappa : float or array_like
            Longitudinal slip (ISO-W, dimensionless; -1 a locked wheel),
            |kappa| up to SLIP_LIMIT.
        fz : float or array_like
            Vertical load [N], 0 to :meth:`load_limit`.
        pressure : float, optional
            Inflation pressure [Pa], MF 6.x only (default INFLPRES, else
            NOMPRES); refused for MF 5.2.
        lmux : float, optional
            Replaces LMUX (positive).
        gamma : float, optional
            Camber [rad], within +-1.
        vx : float or array_like, optional
            Longitudinal speed [m/s], needed if LMUV != 0.

        Returns
        -------
        numpy.ndarray
            Fx0 [N], broadcast over kappa and fz.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the input out of range (``kappa``, ``fz``, ``pressure``,
            ``gamma``, ``lmux``, ``vx``), or where the coefficients give a
            friction not positive, a negative slip stiffness or an overflow.
        """
        return self.terms(kappa, fz, pressure, lmux, gamma, vx).fx0

    def terms(self, kappa, fz, pressure=None, lmux=None, gamma=0.0, vx=None) -> FxTerms:
        """Fx0 with its intermediate terms Bx, Cx, Dx, Ex, SHx, SVx, Kxk, mux.

        Parameters
        ----------
        kappa, fz, pressure, lmux, gamma, vx
            As :meth:`fx0`.

        Returns
        -------
        FxTerms
            fx0 and kxk [N], dx and svx [N], shx (slip), bx, cx, ex, mux and
            dfz (dimensionless), broadcast over kappa and fz.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            As :meth:`fx0`.
        """
        c = self.coefficients
        kappa = self._slip(kappa)
        fz = self._load(fz)
        gamma = _finite("gamma", gamma)
        if np.any(np.abs(gamma) > 1.0):
            raise ParameterError("gamma", "camber must lie within +-1 rad")
        with np.errstate(all="ignore"):  # overflow is refused below, by name
            return self._terms(c, kappa, fz, gamma, pressure, lmux, vx)

    def _terms(self, c, kappa, fz, gamma, pressure, lmux, vx):
        dfz = self._dfz(fz)
        dpi = self._dpi(pressure)
        lmux_star = self._lmux_star(lmux, kappa, vx)
        if self.version == "5.2":
            lmux_prime = lmux_star
            pressure_mu = pressure_k = 1.0
        else:
            a = self.a_mu
            lmux_prime = a * lmux_star / (1.0 + (a - 1.0) * lmux_star)
            pressure_mu = 1.0 + c["PPX3"] * dpi + c["PPX4"] * dpi ** 2
            pressure_k = 1.0 + c["PPX1"] * dpi + c["PPX2"] * dpi ** 2
        cx = c["PCX1"] * c["LCX"]
        mux = ((c["PDX1"] + c["PDX2"] * dfz) * pressure_mu * (1.0 - c["PDX3"] * gamma ** 2)
               * lmux_star)
        if np.any(mux <= 0.0):
            self._refuse_at(mux, "friction mux = (PDX1 + PDX2 dfz)(1 + PPX3 dpi + PPX4 dpi^2)"
                                 "(1 - PDX3 gamma^2) LMUX is not positive", fz, dfz, dpi, gamma)
        dx = mux * fz
        kxk = fz * (c["PKX1"] + c["PKX2"] * dfz) * np.exp(c["PKX3"] * dfz) * pressure_k * c["LKX"]
        if np.any(kxk < 0.0):
            self._refuse_at(kxk, "slip stiffness Kxk = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz)"
                                 "(1 + PPX1 dpi + PPX2 dpi^2) LKX is negative (a braked wheel "
                                 "would push forward)", fz, dfz, dpi, gamma)
        bx = kxk / (cx * dx + EPS_X)
        shx = (c["PHX1"] + c["PHX2"] * dfz) * c["LHX"]
        svx = fz * (c["PVX1"] + c["PVX2"] * dfz) * c["LVX"] * lmux_prime
        kx = kappa + shx
        ex = ((c["PEX1"] + c["PEX2"] * dfz + c["PEX3"] * dfz ** 2)
              * (1.0 - c["PEX4"] * np.sign(kx)) * c["LEX"])
        ex = np.minimum(ex, 1.0)
        bk = bx * kx
        fx0 = dx * np.sin(cx * np.arctan(bk - ex * (bk - np.arctan(bk)))) + svx
        if not np.all(np.isfinite(fx0)):
            bad = np.unravel_index(np.argmin(np.isfinite(fx0)), np.shape(fx0))
            k, f = (float(np.broadcast_to(x, np.shape(fx0))[bad]) for x in (kappa, fz))
            raise ParameterError("fz", f"Fx0 overflows at kappa = {k:.6g}, fz = {f:.6g} N with "
                                       "this tyre's coefficients; give a load and slip nearer "
                                       f"the file's range (FNOMIN = {c['FNOMIN']:g} N)")
        return FxTerms(fx0=fx0, kxk=kxk, bx=bx, cx=cx, dx=dx, ex=ex, shx=shx, svx=svx,
                       mux=mux, dfz=dfz)

    def _refuse_at(self, values, what, fz, dfz, dpi, gamma):
        """ParameterError naming the input (load, pressure or camber) at which
        ``values`` (mux or Kxk) left its physical range: the coefficients are
        fine at the nominal point (checked when the tyre was built)."""
        shape = np.shape(values)
        i = np.unravel_index(np.argmin(values), shape)
        at = {name: float(np.broadcast_to(x, shape)[i])
              for name, x in (("fz", fz), ("dfz", dfz), ("dpi", dpi), ("gamma", gamma))}
        name = ("fz" if at["dfz"] != 0.0 else "pressure" if at["dpi"] != 0.0 else
                "gamma" if at["gamma"] != 0.0 else "PDX1")
        c = self.coefficients
        raise ParameterError(name, f"{what} at fz = {at['fz']:.6g} N (dfz = {at['dfz']:.4g}, "
                                   f"dpi = {at['dpi']:.4g}, gamma = {at['gamma']:.4g} rad): the "
                                   f"tyre's load and pressure terms (PDX2 = {c['PDX2']:g}, "
                                   f"PKX2 = {c['PKX2']:g}, ...) describe no tyre there; "
                                   f"FNOMIN = {c['FNOMIN']:g} N")

    def slip_stiffness(self, fz, pressure=None):
        """The longitudinal slip stiffness Kxk = dFx0/dkappa at kappa = -SHx
        (eq. 4.E15).

        Parameters
        ----------
        fz : float or array_like
            Vertical load [N], 0 to :meth:`load_limit`.
        pressure : float, optional
            Inflation pressure [Pa], MF 6.x only (default INFLPRES, else
            NOMPRES); refused for MF 5.2.

        Returns
        -------
        numpy.ndarray
            Kxk [N] (per unit slip).

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``fz`` or ``pressure`` out of range.
        """
        c = self.coefficients
        fz = self._load(fz)
        dfz = self._dfz(fz)
        kxk = fz * (c["PKX1"] + c["PKX2"] * dfz) * np.exp(c["PKX3"] * dfz) * c["LKX"]
        if self.version != "5.2":
            dpi = self._dpi(pressure)
            kxk = kxk * (1.0 + c["PPX1"] * dpi + c["PPX2"] * dpi ** 2)
        return kxk

    # ------------------------------------------------------------------ relaxation
    def relaxation_length(self, fz, pressure=None):
        """Longitudinal relaxation length sigma_kappa [m], load dependent.

        MF 5.2 (MF-Tyre equation manual, as MFeval)::

            sigma = Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz) LSGKP R0 / FNOMIN

        The PTX3 exponent follows MFeval/TNO (minus). Project Chrono's
        ``ChPac02Tire::CalcSigmaK`` uses ``exp(+PTX3 dfz)`` and ``R0 / Fz0'``;
        the two agree at Fz = FNOMIN (with LFZO = 1) and differ elsewhere.

        MF 6.x (Besselink et al. 2010 eqs. 17-19)::

            Cx    = LONGITUDINAL_STIFFNESS (1 + PCFX1 dfz + PCFX2 dfz^2)(1 + PCFX3 dpi)
            sigma = |Kxk / Cx|

        Zero where PTX1..3 are zero (no relaxation data): see
        :class:`~bikemodels.tyre.transient.TransientSlip` for the fallback.

        Parameters
        ----------
        fz : float or array_like
            Vertical load [N], 0 to :meth:`load_limit`.
        pressure : float, optional
            Inflation pressure [Pa], MF 6.x only (default INFLPRES, else
            NOMPRES); refused for MF 5.2.

        Returns
        -------
        numpy.ndarray
            sigma_kappa [m].

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming ``fz`` or ``pressure`` out of range, or the key the
            formula needs that the file lacks (UNLOADED_RADIUS,
            LONGITUDINAL_STIFFNESS).
        """
        c = self.coefficients
        fz = self._load(fz)
        dfz = self._dfz(fz)
        if self.version == "5.2":
            if pressure is not None:
                raise ParameterError("pressure", "MF 5.2 has no inflation-pressure terms")
            r0 = self._need("UNLOADED_RADIUS")
            return (fz * (c["PTX1"] + c["PTX2"] * dfz) * np.exp(-c["PTX3"] * dfz)
                    * c["LSGKP"] * r0 / c["FNOMIN"])
        cx0 = self._need("LONGITUDINAL_STIFFNESS")
        dpi = self._dpi(pressure)
        carcass = cx0 * (1.0 + c["PCFX1"] * dfz + c["PCFX2"] * dfz ** 2) * (1.0 + c["PCFX3"] * dpi)
        return np.abs(self.slip_stiffness(fz, pressure) / carcass)

    # ------------------------------------------------------------------ My
    def my(self, fz, vx, fx=0.0, vr=None, pressure=None, gamma=0.0, v_low=None):
        """Rolling-resistance moment My [N m] (ISO-W: negative when rolling
        forward). MFeval ``My.jl`` (MF 5.2: MF-Tyre manual; MF 6.x: Besselink
        2010 eq. A48, since book eq. 4.E70 has a sign error)::

            5.2: My = -R0 Fz  LMY (QSY1 + QSY2 Fx/Fz0 + QSY3 |Vx/V0| + QSY4 (Vx/V0)^4)
            6.x: My = -R0 Fz0 LMY (QSY1 + QSY2 Fx/Fz0 + QSY3 |Vx/V0| + QSY4 (Vx/V0)^4
                                   + (QSY5 + QSY6 Fz/Fz0) gamma^2) (Fz/Fz0)^QSY7 (p/p0)^QSY8

        with Fz0 = FNOMIN, V0 = LONGVL, p0 = NOMPRES. The sign follows the
        rolling speed ``vr = Omega Re`` (default ``vx``): it is multiplied by
        ``vr / smooth_abs(vr, v_low)``, which is sign(vr) above ``v_low``
        (default VXLOW, else 1 m/s) and goes smoothly through 0 below, so a
        locked or stopped wheel has no rolling resistance and nothing chatters.

        Parameters
        ----------
        fz : float or array_like
            Vertical load [N], 0 to :meth:`load_limit`.
        vx : float or array_like
            Longitudinal speed [m/s].
        fx : float or array_like, optional
            Longitudinal force [N].
        vr : float or array_like, optional
            Rolling speed Omega Re [m/s] (default ``vx``).
        pressure : float, optional
            Inflation pressure [Pa], MF 6.x only (default INFLPRES, else
            NOMPRES); refused for MF 5.2.
        gamma : float, optional
            Camber [rad].
        v_low : float, optional
            Speed below which the sign goes smoothly through 0 [m/s]
            (default VXLOW, else 1).

        Returns
        -------
        numpy.ndarray
            My [N m], negative when rolling forward (ISO-W).

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the input that is not finite or out of range, or the key
            the formula needs that the file lacks (UNLOADED_RADIUS, LONGVL,
            NOMPRES).
        """
        c = self.coefficients
        fz = self._load(fz)
        vx = _finite("vx", vx)
        fx = _finite("fx", fx)
        vr = vx if vr is None else _finite("vr", vr)
        gamma = _finite("gamma", gamma)
        v_low = self._v_low(v_low)
        r0, fz0 = self._need("UNLOADED_RADIUS"), c["FNOMIN"]
        speed = c["QSY1"] + c["QSY2"] * fx / fz0
        if c["QSY3"] or c["QSY4"]:
            v0 = self._need("LONGVL")
            speed = speed + c["QSY3"] * np.abs(vx / v0) + c["QSY4"] * (vx / v0) ** 4
        if self.version == "5.2":
            if pressure is not None:
                raise ParameterError("pressure", "MF 5.2 has no inflation-pressure terms")
            my = -r0 * fz * c["LMY"] * speed
        else:
            p_ratio = 1.0
            if c["QSY8"]:
                p_ratio = self._pressure(pressure) / self._need("NOMPRES")
            load = np.where(fz > 0.0, (fz / fz0) ** c["QSY7"], 0.0)
            my = (-r0 * fz0 * c["LMY"] * (speed + (c["QSY5"] + c["QSY6"] * fz / fz0) * gamma ** 2)
                  * load * p_ratio ** c["QSY8"])
        return my * (vr / smooth_abs(vr, v_low))

    # ------------------------------------------------------------------ helpers
    def load_limit(self) -> float:
        """The largest load accepted [N]: LOAD_LIMIT x FNOMIN LFZO."""
        return LOAD_LIMIT * self.coefficients["FNOMIN"] * self.coefficients["LFZO"]

    def _load(self, fz):
        """Loads as a float array, negative ones clipped to 0 (a lifted wheel);
        beyond :meth:`load_limit` a ParameterError naming ``fz``."""
        fz = np.maximum(_finite("fz", fz), 0.0)
        limit = self.load_limit()
        if np.any(fz > limit):
            raise ParameterError("fz", f"load {np.max(fz):.6g} N is above the limit "
                                       f"{LOAD_LIMIT:g} x FNOMIN LFZO = {limit:.6g} N, where "
                                       "the Magic Formula's load terms describe no tyre")
        return fz

    @staticmethod
    def _slip(kappa):
        kappa = _finite("kappa", kappa)
        if np.any(np.abs(kappa) > SLIP_LIMIT):
            raise ParameterError("kappa", f"slip {np.max(np.abs(kappa)):.6g} is beyond the limit "
                                          f"|kappa| <= {SLIP_LIMIT:g} (ISO-W: -1 is a locked "
                                          "wheel)")
        return kappa

    def _dfz(self, fz):
        fz0p = self.coefficients["LFZO"] * self.coefficients["FNOMIN"]
        return (fz - fz0p) / fz0p

    def _pressure(self, pressure):
        c = self.coefficients
        if pressure is None:
            p = c["INFLPRES"] if c["INFLPRES"] is not None else c["NOMPRES"]
            if p is None:
                raise ParameterError("NOMPRES", "missing: needed for the pressure terms")
            return p
        p = _finite("pressure", pressure)
        if np.any(p <= 0.0):
            raise ParameterError("pressure", "must be positive (absolute gauge value in Pa)")
        return p

    def _dpi(self, pressure):
        c = self.coefficients
        if self.version == "5.2":
            if pressure is not None:
                raise ParameterError("pressure", "MF 5.2 has no inflation-pressure terms")
            return 0.0
        if pressure is None and c["NOMPRES"] is None:
            return 0.0  # no pressure data: the file is at its nominal pressure
        p0 = self._need("NOMPRES")
        return (self._pressure(pressure) - p0) / p0

    def _lmux_star(self, lmux, kappa, vx):
        c = self.coefficients
        if lmux is None:
            lmux = c["LMUX"]
        else:
            lmux = _finite("lmux", lmux)
            if np.any(lmux <= 0.0):
                raise ParameterError("lmux", "the friction scaling factor must be positive")
        if self.version == "5.2" or c["LMUV"] == 0.0:
            return lmux
        if vx is None:
            raise ParameterError("vx", "needed: LMUV != 0 makes friction depend on slip speed")
        slip_speed = np.abs(kappa) * np.abs(_finite("vx", vx))  # |Vsx| = |kappa| |Vx|
        return lmux / (1.0 + c["LMUV"] * slip_speed / self._need("LONGVL"))

    def _v_low(self, v_low):
        if v_low is None:
            v_low = self.coefficients["VXLOW"] or 1.0
        if not (np.isfinite(v_low) and v_low > 0.0):
            raise ParameterError("v_low", f"must be a positive speed in m/s, got {v_low!r}")
        return float(v_low)

    def _need(self, key):
        value = self.coefficients.get(key)
        if value is None:
            raise ParameterError(key, "missing from the tyre property file, and needed here")
        return value



def _checked_scaling(factors):
    out = {}
    for key, value in factors.items():
        key = key.upper()
        if key not in SCALING_DEFAULTS:
            raise ParameterError(key, f"not a longitudinal scaling factor "
                                      f"({', '.join(SCALING_DEFAULTS)})")
        value = float(value)
        if not np.isfinite(value) or (value < 0.0 if key == "LMUV" else value <= 0.0):
            raise ParameterError(key, f"scaling factor must be finite and positive, got {value!r}")
        out[key] = value
    return out


def _located(props, exc):
    """``exc`` (a ParameterError about a coefficient) with the file and line
    the coefficient came from, when it came from a file."""
    key = exc.parameter
    try:
        entry = props.entry(key) if isinstance(key, str) else None
    except ParameterError:
        entry = None
    if entry is None:
        return exc
    located = ParameterError(key, str(exc).split(": ", 1)[1] + f" (in {props.path}, line "
                                                                f"{entry.line})")
    return located


def _report_defaults(props, keys, strict):
    from .tir import TyreFileWarning  # tir.py does not import this module

    defaults = {k: SCALING_DEFAULTS.get(k, 0.0) for k in keys}
    listed = ", ".join(f"{k} = {v:g}" for k, v in defaults.items())
    what = (f"lacks {len(keys)} coefficient(s) of a complete MF {props.version} file "
            f"(cut short?): {listed}")
    if strict:
        raise FileFormatError(props.path, None, what)
    warnings.warn(f"{props.path}: {what} used as defaults", TyreFileWarning, stacklevel=3)


def _check_coefficients(c, version, changed=None):
    """Raise ParameterError for a non-finite or out-of-range coefficient
    (only those in ``changed``, when given, are checked for finiteness)."""
    for key, value in (c if changed is None else changed).items():
        if value is not None and not math.isfinite(value):
            raise ParameterError(key, f"is not finite ({value!r})")
        if (value is not None and key[:1] in "PQL" and key not in OPTIONAL_KEYS
                and abs(value) > COEFFICIENT_LIMIT):
            raise ParameterError(key, f"{value!r} is beyond the limit |{key}| <= "
                                      f"{COEFFICIENT_LIMIT:g} for a dimensionless coefficient")
    dfz_max = LOAD_LIMIT - 1.0  # the largest dfz of an allowed load
    for key in ("PKX3", "PTX3"):
        if abs(c[key]) * dfz_max > _EXP_LIMIT:
            raise ParameterError(key, f"{c[key]!r} makes exp({key} dfz) overflow within the "
                                      f"allowed loads (dfz up to {dfz_max:g}); |{key}| must be "
                                      f"at most {_EXP_LIMIT / dfz_max:.3g}")
    if c["PKX1"] * c["LKX"] <= 0.0:
        raise ParameterError("PKX1", f"slip stiffness Kxk/Fz = PKX1 LKX at FNOMIN must be "
                                     f"positive, got PKX1 = {c['PKX1']!r}, LKX = {c['LKX']!r}: "
                                     "a braked wheel (kappa < 0) would push forward")
    if c["FNOMIN"] <= 0.0:
        raise ParameterError("FNOMIN", f"nominal load must be positive, got {c['FNOMIN']!r}")
    if c["LFZO"] <= 0.0:
        raise ParameterError("LFZO", f"must be positive, got {c['LFZO']!r}")
    if c["PCX1"] * c["LCX"] <= 0.0:
        raise ParameterError("PCX1", "shape factor Cx = PCX1*LCX must be positive (eq. 4.E11)")
    if c["PDX1"] <= 0.0:
        raise ParameterError("PDX1", "peak friction PDX1 must be positive")
    for key in ("UNLOADED_RADIUS", "LONGVL", "NOMPRES", "LONGITUDINAL_STIFFNESS"):
        if c.get(key) is not None and c[key] <= 0.0:
            raise ParameterError(key, f"must be positive, got {c[key]!r}")
