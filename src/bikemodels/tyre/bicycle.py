"""The bicycle tyre shipped with the package, and how its values were derived.

No public longitudinal Magic Formula data exist for a bicycle tyre (we
found none in MF-Tyre, Chrono, MFeval or the literature), so, like Maier et al. (2017), we
derive one: a 47-622 (28 x 1.75 in) trekking tyre as on their test bike,
with their radius, radial stiffness and damping (Table 2), and Fx fitted to
Burckhardt's dry-asphalt curve (the "good" grip). Each number and each
assumption is listed in the comment block of the file itself;
:func:`derive_bicycle_tyre` rebuilds it (``tests/tyre/test_bicycle.py``
checks that it still does).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .burckhardt import GRIPS
from .fit import (BICYCLE_LOADS, GRIP_KEYS, GRIP_SECTION, SHAPE_KEYS, fit_errors,
                  fit_mf_to_burckhardt)
from .magic_formula import MagicFormula
from .tir import Entry, Section, TyreProperties, read_tir

__all__ = ["BICYCLE_TYRE_PATH", "load_bicycle_tyre", "derive_bicycle_tyre", "BASE_GRIP"]

BICYCLE_TYRE_PATH = Path(__file__).resolve().parent / "data" / "bicycle_47-622.tir"
BASE_GRIP = "good"  # the grip the coefficients themselves are fitted to (scaling = 1)

UNLOADED_RADIUS = 0.353  # m, Maier et al. 2017 Table 2 (given there as the static radius)
VERTICAL_STIFFNESS = 200e3  # N/m, ibid.
VERTICAL_DAMPING = 1e3  # N s/m, ibid.
FNOMIN = 500.0  # N: about half of a 100 kg bicycle with rider (assumption)
WIDTH, RIM_RADIUS, RIM_WIDTH = 0.047, 0.311, 0.019  # m: ETRTO 47-622 on a 19-622 rim
CARCASS_STIFFNESS = 200e3  # N/m, longitudinal, taken equal to the radial (assumption)
ROLLING_RESISTANCE = 0.006  # My / (R0 Fz) of a trekking tyre at ~4 bar (assumption)
LONGVL = 5.5556  # m/s (20 km/h): the paper's lift-off tests start at 20 km/h
VXLOW = 1.0  # m/s


def load_bicycle_tyre() -> TyreProperties:
    """The shipped 47-622 trekking tyre.

    Returns
    -------
    ~bikemodels.tyre.tir.TyreProperties
        The property file :data:`BICYCLE_TYRE_PATH` (MF 5.2, SI units), read.
    """
    return read_tir(BICYCLE_TYRE_PATH)


def derive_bicycle_tyre() -> TyreProperties:
    """Build the shipped tyre from this module's constants and the fits.

    Radius, radial stiffness and damping of Maier et al. (2017) Table 2; Fx0
    fitted to Burckhardt's dry-asphalt curve (the "good" grip) over
    :data:`~bikemodels.tyre.fit.BICYCLE_LOADS`; the grips' scaling factors
    fitted per grip. Takes a few seconds (the fits).

    Returns
    -------
    ~bikemodels.tyre.tir.TyreProperties
        The property file as it should be written, its comment header listing
        every value and the fit quality (path ``<derived>``).
    """
    model = {"PROPERTY_FILE_FORMAT": "PAC2002", "FITTYP": 6, "USE_MODE": 11,
             "LONGVL": LONGVL, "VXLOW": VXLOW}
    dimension = {"UNLOADED_RADIUS": UNLOADED_RADIUS, "WIDTH": WIDTH,
                 "ASPECT_RATIO": round((UNLOADED_RADIUS - RIM_RADIUS) / WIDTH, 4),
                 "RIM_RADIUS": RIM_RADIUS, "RIM_WIDTH": RIM_WIDTH}
    vertical = {"VERTICAL_STIFFNESS": VERTICAL_STIFFNESS, "VERTICAL_DAMPING": VERTICAL_DAMPING,
                "FNOMIN": FNOMIN}
    scaling = {k: 1.0 for k in ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX",
                                "LSGKP", "LMY")}
    template = {"PCX1": 1.6, "PDX1": 1.2, "PDX2": 0.0, "PDX3": 0.0, "PEX1": 0.5, "PEX2": 0.0,
                "PEX3": 0.0, "PEX4": 0.0, "PKX1": 20.0, "PKX2": 0.0, "PKX3": 0.0,
                "PHX1": 0.0, "PHX2": 0.0, "PVX1": 0.0, "PVX2": 0.0}
    base = MagicFormula.from_coefficients(dict(template, FNOMIN=FNOMIN,
                                               UNLOADED_RADIUS=UNLOADED_RADIUS), "5.2")
    shape = fit_mf_to_burckhardt(base, GRIPS[BASE_GRIP], keys=SHAPE_KEYS, fz=BICYCLE_LOADS)
    longitudinal = dict(template, **{k: round(v, 6) for k, v in shape.coefficients.items()})
    # sigma(FNOMIN) = Kxk / Cx = PKX1 FNOMIN / Cx; MF 5.2 writes it PTX1 R0.
    ptx1 = longitudinal["PKX1"] * FNOMIN / (CARCASS_STIFFNESS * UNLOADED_RADIUS)
    longitudinal.update(PTX1=round(ptx1, 6), PTX2=0.0, PTX3=0.0)
    rolling = {"QSY1": ROLLING_RESISTANCE, "QSY2": 0.0, "QSY3": 0.0, "QSY4": 0.0}

    fitted = MagicFormula.from_coefficients(dict(longitudinal, FNOMIN=FNOMIN,
                                                 UNLOADED_RADIUS=UNLOADED_RADIUS), "5.2")
    grips, quality = {}, []
    for name, grip in GRIPS.items():
        result = fit_mf_to_burckhardt(fitted, grip, keys=GRIP_KEYS, fz=BICYCLE_LOADS)
        for key, value in result.coefficients.items():
            grips[f"{name.upper()}_{key}"] = round(value, 6)
        quality.append(f"!   {name:<7s} {grip.surface:<16s} mu_A {grip.mu_adhesion:.3f}  "
                       f"s_c {grip.critical_slip:.3f}  mu_S {grip.mu_sliding:.3f}   "
                       f"max {100 * result.max_error:.1f} %, rms {100 * result.rms_error:.1f} %")

    sections = [
        _section("MDI_HEADER", {"FILE_TYPE": "tir", "FILE_VERSION": 3.0, "FILE_FORMAT": "ASCII"}),
        _section("UNITS", {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radians",
                           "MASS": "kg", "TIME": "second"}),
        _section("MODEL", model),
        _section("DIMENSION", dimension),
        _section("VERTICAL", vertical),
        _section("LONG_SLIP_RANGE", {"KPUMIN": -1.0, "KPUMAX": 1.0}),
        _section("VERTICAL_FORCE_RANGE", {"FZMIN": min(BICYCLE_LOADS),
                                          "FZMAX": max(BICYCLE_LOADS)}),
        _section("SCALING_COEFFICIENTS", scaling),
        _section("LONGITUDINAL_COEFFICIENTS", longitudinal),
        _section("ROLLING_COEFFICIENTS", rolling),
        _section(GRIP_SECTION, grips),
    ]
    return TyreProperties(sections, _header(shape, longitudinal, quality), path="<derived>")


def _worst_slip(result):
    errors = fit_errors(result.tyre, result.target, result.fz, result.kappa)
    return float(result.kappa[np.unravel_index(np.argmax(np.abs(errors)), errors.shape)[1]])


def _section(name, values):
    section = Section(name, 0)
    for key, value in values.items():
        section.entries[key] = Entry(value, 0)
    return section


def _header(shape, longitudinal, quality):
    loads = ", ".join(f"{f:g}" for f in BICYCLE_LOADS)
    lines = [
        "!======================================================================",
        "! bikemodels: 47-622 (28 x 1.75 in) trekking bicycle tyre, MF 5.2 (PAC2002 form)",
        "! Derived by the bikemodels project (bikemodels.tyre.bicycle.derive_bicycle_tyre);",
        "! not a measured tyre. Longitudinal (in-plane) model only: Fz, Fx, My.",
        "!",
        "! Sources",
        "!   Maier, Gyoerfi, Wrede, Kasper (2017), Multibody Syst. Dyn., DOI",
        "!   10.1007/s11044-017-9576-5, Table 2: radius 0.353 m (given as the static",
        "!   radius; used here as UNLOADED_RADIUS), vertical stiffness 200 kN/m,",
        "!   vertical damping 1 kN s/m. Test bike: trekking e-bike, Schwalbe Marathon",
        "!   Supreme (a 47-622 size is assumed).",
        "!   Burckhardt (1993) via Kiencke & Nielsen (2005): adhesion-slip curves.",
        "!",
        "! Assumptions",
        f"!   FNOMIN = {FNOMIN:g} N (about half the weight of 100 kg bicycle + rider).",
        "!   WIDTH, RIM_RADIUS, RIM_WIDTH from ETRTO 47-622 on a 19-622 rim.",
        "!   Fx: PCX1, PDX1, PEX1, PKX1 fitted by least squares to Burckhardt's dry",
        f"!   asphalt curve ('{BASE_GRIP}' grip) at Fz = {loads} N, kappa = -1..0.",
        "!   Burckhardt's curves do not depend on load, so neither does Fx/Fz here",
        "!   (PDX2 = PEX2 = PEX3 = PKX2 = PKX3 = 0); no shifts (PHX = PVX = 0), so",
        "!   Fx is odd in kappa and driving mirrors braking.",
        f"!   Fit: max error {100 * shape.max_error:.1f} % of peak (at kappa = "
        f"{_worst_slip(shape):.3f}, where",
        "!   an odd Magic Formula cannot follow Burckhardt's bend), rms "
        f"{100 * shape.rms_error:.1f} %.",
        "!   Relaxation length sigma = Kxk / Cx with a longitudinal carcass stiffness",
        f"!   Cx = {CARCASS_STIFFNESS / 1e3:g} kN/m (taken equal to the radial one):",
        f"!   PTX1 = PKX1 FNOMIN / (Cx R0) = {longitudinal['PTX1']:.6g}, i.e. sigma = "
        f"{longitudinal['PTX1'] * UNLOADED_RADIUS:.4f} m at FNOMIN,",
        "!   proportional to Fz (PTX2 = PTX3 = 0).",
        f"!   Rolling resistance QSY1 = {ROLLING_RESISTANCE:g} (My = -QSY1 R0 Fz), typical of a "
        "trekking",
        "!   tyre at about 4 bar; no pressure terms (MF 5.2 has none).",
        "!   Wheel masses and inertias (Table 2 of the paper) belong to the wheel,",
        "!   not to this file: rim 1.16 kg front, 3.08 kg rear; tube and tyre 0.5 kg;",
        "!   Iyy 0.16 kg m^2 each wheel.",
        "!",
        "! Road grips: [BIKEMODELS_GRIPS] holds, for each grip, the scaling factors",
        "! LMUX (grip knob), LKX, LEX, LCX that fit this tyre to the grip's Burckhardt",
        "! curve (bikemodels.tyre.grip_scaling reads them). The mapping of the paper's",
        "! four grips to Burckhardt surfaces is an ASSUMPTION (the paper gives only its",
        "! Fig. 6); see bikemodels/tyre/burckhardt.py:",
        *quality,
        "!======================================================================",
    ]
    return lines
