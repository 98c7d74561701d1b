"""The Magic Formula evaluated by generated C (codegen/tyre_library.py).

The same sympy expressions a generated model inlines, compiled at install
time: ``NativeMagicFormula(tyre).fx0(kappa, fz)`` equals
``MagicFormula.fx0`` (tests/test_tyre_native.py) without numpy temporaries.
"""
from __future__ import annotations

import numpy as np

from .._native import tyre_mf as _lib
from ..errors import BikemodelsError
from .magic_formula import A_MU, MagicFormula

_PROGRAMS = {"5.2": "mf52", "6.1": "mf61", "6.2": "mf61"}  # 6.2 = 6.1 for pure-slip Fx


class NativeMagicFormula:
    """Fx0, Kxk and the relaxation length of one tyre, in generated C."""

    def __init__(self, tyre: MagicFormula):
        c = tyre.coefficients
        if c.get("LMUV"):
            raise BikemodelsError("the generated tyre functions assume LMUV = 0 "
                                  f"(no slip-speed friction decay); this tyre has {c['LMUV']}")
        if tyre.a_mu != A_MU:
            raise BikemodelsError(f"the generated tyre functions use A_mu = {A_MU}, "
                                  f"not {tyre.a_mu}")
        self.version = tyre.version
        self.program = _PROGRAMS[tyre.version]
        keys = _lib.MANIFEST["functions"][self.program]["slot_names"]["p"]
        missing = [k for k in keys if c.get(k) is None and k not in ("UNLOADED_RADIUS",
                                                                    "NOMPRES",
                                                                    "LONGITUDINAL_STIFFNESS")]
        if missing:
            raise BikemodelsError(f"tyre lacks coefficients {missing}")
        # Absent optional keys become NaN: only the outputs that need them are NaN.
        self.p = np.array([np.nan if c.get(k) is None else float(c[k]) for k in keys])
        pressure = c.get("INFLPRES") if c.get("INFLPRES") is not None else c.get("NOMPRES")
        self.default_pressure = pressure

    def _rows(self, kappa, fz, pressure):
        if self.version == "5.2":
            if pressure is not None:
                raise BikemodelsError("MF 5.2 has no inflation-pressure terms")
            k, f = np.broadcast_arrays(np.asarray(kappa, float), np.asarray(fz, float))
            return k.shape, np.column_stack([k.ravel(), f.ravel()])
        if pressure is None:
            pressure = self.default_pressure
            if pressure is None:  # no pressure data: at the nominal pressure (dpi = 0)
                pressure = self.p[list(_lib.MANIFEST["functions"][self.program]
                                       ["slot_names"]["p"]).index("NOMPRES")]
        k, f, pr = np.broadcast_arrays(np.asarray(kappa, float), np.asarray(fz, float),
                                       np.asarray(pressure, float))
        return k.shape, np.column_stack([k.ravel(), f.ravel(), pr.ravel()])

    def evaluate(self, kappa, fz, pressure=None):
        """(fx0 [N], kxk [N], sigma_kappa [m]) broadcast over the inputs."""
        shape, rows = self._rows(kappa, fz, pressure)
        out = _lib.evaluate_rows(self.program, rows, self.p)
        return tuple(out[:, j].reshape(shape) for j in range(3))

    def fx0(self, kappa, fz, pressure=None):
        return self.evaluate(kappa, fz, pressure)[0]
