"""Meijaard et al. (2007) closed-form M, C1, K0, K2 of the knife-edge Whipple bicycle.

An oracle independent of the generated code and of ``codegen/``: the
formulas of J. P. Meijaard, J. M. Papadopoulos, A. Ruina, A. L. Schwab,
"Linearized dynamics equations for the balance and steer of a bicycle: a
benchmark and review", Proc. R. Soc. A 463 (2007) 1955-1982, section 5
(eqs. (5.1)-(5.20)) and appendix A, typed in from the paper. Only for
knife-edge tyres (crown radii 0). ``p`` is a mapping of the benchmark names.
"""
from __future__ import annotations

import math

import numpy as np


def meijaard_matrices(p):
    """(M, C1, K0, K2) of ``M q'' + v C1 q' + (g K0 + v^2 K2) q = f``, q = [roll, steer]."""
    w, c, lam = p["w"], p["c"], p["lam"]
    rR, mR, IRxx, IRyy = p["rR"], p["mR"], p["IRxx"], p["IRyy"]
    xB, zB, mB = p["xB"], p["zB"], p["mB"]
    IBxx, IBzz, IBxz = p["IBxx"], p["IBzz"], p["IBxz"]  # IByy and IHyy do not enter
    xH, zH, mH = p["xH"], p["zH"], p["mH"]
    IHxx, IHzz, IHxz = p["IHxx"], p["IHzz"], p["IHxz"]
    rF, mF, IFxx, IFyy = p["rF"], p["mF"], p["IFxx"], p["IFyy"]
    IRzz, IFzz = IRxx, IFxx  # axisymmetric wheels
    sl, cl = math.sin(lam), math.cos(lam)

    # (5.1)-(5.6): the total system, rigidly locked, about the rear contact
    mT = mR + mB + mH + mF
    xT = (xB * mB + xH * mH + w * mF) / mT
    zT = (-rR * mR + zB * mB + zH * mH - rF * mF) / mT
    ITxx = IRxx + IBxx + IHxx + IFxx + mR * rR ** 2 + mB * zB ** 2 + mH * zH ** 2 + mF * rF ** 2
    ITxz = IBxz + IHxz - mB * xB * zB - mH * xH * zH + mF * w * rF
    ITzz = IRzz + IBzz + IHzz + IFzz + mB * xB ** 2 + mH * xH ** 2 + mF * w ** 2
    # (5.7)-(5.13): the front assembly A = H + F
    mA = mH + mF
    xA = (xH * mH + w * mF) / mA
    zA = (zH * mH - rF * mF) / mA
    IAxx = IHxx + IFxx + mH * (zH - zA) ** 2 + mF * (rF + zA) ** 2
    IAxz = IHxz - mH * (xH - xA) * (zH - zA) + mF * (w - xA) * (rF + zA)
    IAzz = IHzz + IFzz + mH * (xH - xA) ** 2 + mF * (w - xA) ** 2
    uA = (xA - w - c) * cl - zA * sl
    IAll = mA * uA ** 2 + IAxx * sl ** 2 + 2 * IAxz * sl * cl + IAzz * cl ** 2
    IAlx = -mA * uA * zA + IAxx * sl + IAxz * cl
    IAlz = mA * uA * xA + IAxz * sl + IAzz * cl
    # (5.14)-(5.16)
    mu = c * cl / w
    SR, SF = IRyy / rR, IFyy / rF
    ST = SR + SF
    SA = mA * uA + mu * mT * xT
    # (5.17)-(5.20)
    M = np.array([[ITxx, IAlx + mu * ITxz],
                  [IAlx + mu * ITxz, IAll + 2 * mu * IAlz + mu ** 2 * ITzz]])
    K0 = np.array([[mT * zT, -SA],
                   [-SA, -SA * sl]])
    K2 = np.array([[0.0, (ST - mT * zT) * cl / w],
                   [0.0, (SA + SF * sl) * cl / w]])
    C1 = np.array([[0.0, mu * ST + SF * cl + ITxz * cl / w - mu * mT * zT],
                   [-(mu * ST + SF * cl), IAlz * cl / w + mu * (SA + ITzz * cl / w)]])
    return M, C1, K0, K2


def meijaard_eigenvalues(p, speed):
    """The four eigenvalues at ``speed`` from numpy's general eigen-solver,
    sorted by real part then imaginary part, both descending."""
    M, C1, K0, K2 = meijaard_matrices(p)
    K = p["g"] * K0 + speed ** 2 * K2
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -speed * Minv @ C1]])
    ev = np.linalg.eigvals(A)
    return ev[np.lexsort((-ev.imag, -ev.real))]
