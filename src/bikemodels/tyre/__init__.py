"""Tyres: Magic Formula longitudinal force, transient slip, road grips and
MF-Tyre property files (.tir).

Usable on its own (numpy; scipy for fitting) and, through the sympy forms in
``codegen/tyre_mf.py``, inside generated models. Sign convention ISO-W:
``kappa = -(Vx - Omega Re) / |Vx|``, braking kappa < 0, locked wheel -1.

    >>> from bikemodels import tyre
    >>> mf = tyre.MagicFormula(tyre.load_bicycle_tyre())
    >>> fx = mf.fx0(kappa=-0.1, fz=500.0)           # N, negative: braking
    >>> wet = mf.with_scaling(**tyre.grip_scaling(mf, "normal"))
"""
from .bicycle import BICYCLE_TYRE_PATH, derive_bicycle_tyre, load_bicycle_tyre
from .burckhardt import GRIPS, SURFACES, Burckhardt, Grip, burckhardt_mu, from_characteristics
from .fit import BICYCLE_LOADS, FitResult, fit_mf_to_burckhardt, grip_scaling
from .magic_formula import MagicFormula, smooth_abs
from .tir import (MAX_TIR_BYTES, Entry, Section, TyreFileWarning, TyreProperties, format_tir,
                  parse_tir, read_tir, write_tir)
from .transient import TransientSlip, kinematic_slip, slip_velocity
from .vertical import deflection, vertical_force

__all__ = [
    "BICYCLE_LOADS", "BICYCLE_TYRE_PATH", "Burckhardt", "Entry", "FitResult", "GRIPS", "Grip",
    "MAX_TIR_BYTES", "MagicFormula", "SURFACES", "Section", "TransientSlip", "TyreFileWarning",
    "TyreProperties",
    "burckhardt_mu", "deflection", "derive_bicycle_tyre", "fit_mf_to_burckhardt",
    "format_tir", "from_characteristics", "grip_scaling", "kinematic_slip", "load_bicycle_tyre",
    "parse_tir", "read_tir", "slip_velocity", "smooth_abs", "vertical_force", "write_tir",
]
