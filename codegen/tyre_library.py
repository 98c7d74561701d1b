"""The Magic Formula tyre as a generated function library (no mechanics).

The same sympy expressions a model inlines (codegen/tyre_mf.py), emitted on
their own so that the tyre runs natively from Python too: one program per
MF version, all coefficients as parameter slots (names = TIR keys).
"""
from __future__ import annotations

import sympy as sm

from . import tyre_mf
from .program import Argument, Block, build_program

NAME = "tyre_mf"

FX0_KEYS = ["FNOMIN", "LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "PCX1", "PDX1",
            "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3", "PHX1",
            "PHX2", "PVX1", "PVX2"]
KEYS = {
    "5.2": FX0_KEYS + ["PTX1", "PTX2", "PTX3", "LSGKP", "UNLOADED_RADIUS"],
    "6.1": FX0_KEYS + ["PPX1", "PPX2", "PPX3", "PPX4", "NOMPRES", "LONGITUDINAL_STIFFNESS",
                       "PCFX1", "PCFX2", "PCFX3"],
}


def _program(version):
    coeffs = tyre_mf.coefficient_symbols(KEYS[version])
    kappa, fz, pressure = sm.symbols("kappa fz pressure", real=True)
    inputs = [kappa, fz] + ([pressure] if version != "5.2" else [])
    docs = ["kappa [-]: longitudinal slip (ISO-W, -1 locked)", "fz [N]: vertical load"]
    if version != "5.2":
        docs.append("pressure [Pa]: inflation pressure")
    p = pressure if version != "5.2" else None
    blocks = [
        Block("fx0", (1,), [tyre_mf.fx0_expression(kappa, fz, coeffs, version, pressure=p)],
              "pure-slip longitudinal force (Pacejka 2012 eq. 4.E9)", "N"),
        Block("kxk", (1,), [tyre_mf.slip_stiffness_expression(fz, coeffs, version, pressure=p)],
              "slip stiffness dFx0/dkappa at kappa = -SHx (eq. 4.E15)", "N"),
        Block("sigma_kappa", (1,),
              [tyre_mf.relaxation_length_expression(fz, coeffs, version, pressure=p)],
              "longitudinal relaxation length", "m"),
    ]
    name = "mf" + version.replace(".", "")
    args = [Argument("q", inputs, docs),
            Argument("p", list(coeffs.values()), [f"{k}: TIR key" for k in coeffs])]
    return build_program(name, f"Magic Formula {version} longitudinal, pure slip", args, blocks)


def build_programs():
    return [_program(version) for version in KEYS]
