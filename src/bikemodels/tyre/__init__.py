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
from .._lazy import lazy_names

__all__ = [
    "BICYCLE_LOADS", "BICYCLE_TYRE_PATH", "Burckhardt", "Entry", "FitResult", "GRIPS", "Grip",
    "MAX_TIR_BYTES", "MagicFormula", "SURFACES", "Section", "TransientSlip", "TyreFileWarning",
    "TyreProperties",
    "burckhardt_mu", "deflection", "derive_bicycle_tyre", "fit_mf_to_burckhardt",
    "format_tir", "from_characteristics", "grip_scaling", "kinematic_slip", "load_bicycle_tyre",
    "parse_tir", "read_tir", "slip_velocity", "smooth_abs", "vertical_force", "write_tir",
]
# imported on first use: the command line reads its options from
# bikemodels.tyre.cli without loading numpy (see bikemodels._lazy)
__getattr__, __dir__ = lazy_names(__name__, {
    ".bicycle": ["BICYCLE_TYRE_PATH", "derive_bicycle_tyre", "load_bicycle_tyre"],
    ".burckhardt": ["GRIPS", "SURFACES", "Burckhardt", "Grip", "burckhardt_mu",
                    "from_characteristics"],
    ".fit": ["BICYCLE_LOADS", "FitResult", "fit_mf_to_burckhardt", "grip_scaling"],
    ".magic_formula": ["MagicFormula", "smooth_abs"],
    ".tir": ["MAX_TIR_BYTES", "Entry", "Section", "TyreFileWarning", "TyreProperties",
             "format_tir", "parse_tir", "read_tir", "write_tir"],
    ".transient": ["TransientSlip", "kinematic_slip", "slip_velocity"],
    ".vertical": ["deflection", "vertical_force"],
})
