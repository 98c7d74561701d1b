"""The Magic Formula evaluated by generated C (codegen/tyre_library.py).

The same sympy expressions a generated model inlines, compiled at install
time: ``NativeMagicFormula(tyre).fx0(kappa, fz)`` equals
``MagicFormula.fx0`` (tests/tyre/test_native.py) without numpy temporaries.
``fx0`` runs the batched loop of generated/tyre_mf_batch.c (Fx0 only; with
GCC on x86-64 glibc >= 2.35 it is vectorised with glibc's SIMD libm and
picks AVX-512/AVX2 code at load time); ``evaluate`` gives Fx0, Kxk and the
relaxation length per point from generated/tyre_mf.c.
"""
from __future__ import annotations

import numpy as np

from .._native import tyre_mf as _lib
from .._native import tyre_mf_batch as _batch
from ..errors import BikemodelsError, ParameterError
from .magic_formula import A_MU, MagicFormula

_PROGRAMS = {"5.2": "mf52", "6.1": "mf61", "6.2": "mf61"}  # 6.2 = 6.1 for pure-slip Fx
OUTPUTS = ("fx0", "kxk", "sigma_kappa")  # the generated functions' output slots, in order


class NativeMagicFormula:
    """Fx0, Kxk and the relaxation length of one tyre, in generated C.

    Parameters
    ----------
    tyre : ~bikemodels.tyre.magic_formula.MagicFormula
        The tyre (MF 5.2, 6.1 or 6.2 pure longitudinal slip).

    Attributes
    ----------
    version : str
        The Magic Formula version.
    keys : tuple of str
        The coefficient slots of the generated program, in order.
    default_pressure : float or None
        Inflation pressure [Pa] used when none is given.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If the tyre uses what the generated functions do not (LMUV, another
        A_mu) or lacks a coefficient they need.
    """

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
        self.keys = tuple(keys)  # the coefficient slots, in the order of self.p
        missing = [k for k in keys if c.get(k) is None and k not in ("UNLOADED_RADIUS",
                                                                    "NOMPRES",
                                                                    "LONGITUDINAL_STIFFNESS")]
        if missing:
            raise BikemodelsError(f"tyre lacks coefficients {missing}")
        self._tyre = tyre
        # Absent optional keys: NaN in their slots, and the output that needs
        # them (the relaxation length) is refused by name.
        self.p = np.array([np.nan if c.get(k) is None else float(c[k]) for k in keys])
        sigma_keys = ("UNLOADED_RADIUS",) if self.version == "5.2" else ("LONGITUDINAL_STIFFNESS",)
        self._sigma_missing = next((k for k in sigma_keys if c.get(k) is None), None)
        self._nominal_only = "NOMPRES" in keys and c.get("NOMPRES") is None
        if self._nominal_only:  # no pressure data: at the nominal pressure (dpi = 0)
            self.p[list(keys).index("NOMPRES")] = 1.0
            self.default_pressure = 1.0
        else:
            pressure = c.get("INFLPRES") if c.get("INFLPRES") is not None else c.get("NOMPRES")
            self.default_pressure = pressure

    def _rows(self, kappa, fz, pressure):
        # The library's input checks (finite, |kappa| and Fz within their limits).
        kappa, fz = self._tyre._slip(kappa), self._tyre._load(fz)
        if self.version == "5.2":
            if pressure is not None:
                raise BikemodelsError("MF 5.2 has no inflation-pressure terms")
            k, f = np.broadcast_arrays(kappa, fz)
            return k.shape, np.column_stack([k.ravel(), f.ravel()]), None
        k, f, pr = np.broadcast_arrays(kappa, fz, self._pressure(pressure))
        return k.shape, np.column_stack([k.ravel(), f.ravel(), pr.ravel()]), pr

    def evaluate(self, kappa, fz, pressure=None, outputs=OUTPUTS):
        """Fx0, Kxk and the relaxation length per point, broadcast over the inputs.

        Parameters
        ----------
        kappa : float or array_like
            Longitudinal slip (ISO-W), within the library's limits.
        fz : float or array_like
            Vertical load [N], within the library's limits.
        pressure : float or array_like, optional
            Inflation pressure [Pa] (MF 6.x only); default the file's.
        outputs : sequence of str, optional
            A subset of ``fx0`` [N], ``kxk`` [N] (slip stiffness dFx0/dkappa at
            kappa = 0) and ``sigma_kappa`` [m], in the order wanted.

        Returns
        -------
        tuple of numpy.ndarray
            One array per output, in the broadcast shape.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming an unknown output, the file key missing for the relaxation
            length, an input out of range, or ``fz`` where the formula overflows.
        ~bikemodels.errors.BikemodelsError
            If a pressure is given to an MF 5.2 tyre.
        """
        unknown = [o for o in outputs if o not in OUTPUTS]
        if unknown:
            raise ParameterError("outputs", f"{unknown[0]!r} is not one of {', '.join(OUTPUTS)}")
        if "sigma_kappa" in outputs and self._sigma_missing:
            raise ParameterError(self._sigma_missing, "missing from the tyre property file, "
                                                      "and needed for the relaxation length")
        shape, rows, pr = self._rows(kappa, fz, pressure)
        out = _lib.evaluate_rows(self.program, rows, self.p)
        if rows.shape[0]:
            self._check(rows[:, 1], pr, {o: out[:, OUTPUTS.index(o)] for o in OUTPUTS
                                         if o != "sigma_kappa" or not self._sigma_missing})
        return tuple(out[:, OUTPUTS.index(o)].reshape(shape) for o in outputs)

    def _check(self, fz, pressure, columns):
        """What the library refuses, refused here too (never a NaN out):
        friction and slip stiffness positive at the extreme loads and
        pressures asked for (both are linear in the load), and every output
        in ``columns`` ({name: values}) finite."""
        lo, hi = np.argmin(fz), np.argmax(fz)
        extremes = dict(kappa=0.0, fz=fz[[lo, hi]])
        if pressure is not None:
            extremes["pressure"] = pressure.ravel()[[lo, hi]]
        self._tyre.terms(**extremes)
        for name, values in columns.items():
            finite = np.isfinite(values)
            if not finite.all():
                row = int(np.argmin(finite))
                raise ParameterError("fz", f"the generated Magic Formula overflows ({name}) at "
                                           f"fz = {fz[row]:.6g} N with this tyre's coefficients")

    def fx0(self, kappa, fz, pressure=None, threads=1):
        """The pure-slip longitudinal force Fx0, as ``MagicFormula.fx0``.

        Fx0 alone, by the batched loop of generated/tyre_mf_batch.c (SIMD where
        the build allows, no GIL, no per-point Python).

        Parameters
        ----------
        kappa : float or array_like
            Longitudinal slip (ISO-W), within the library's limits.
        fz : float or array_like
            Vertical load [N], within the library's limits.
        pressure : float or array_like, optional
            Inflation pressure [Pa] (MF 6.x only); default the file's.
        threads : int, optional
            Split the points over that many threads, >= 1.

        Returns
        -------
        numpy.ndarray
            Fx0 [N] in the broadcast shape (ISO-W: negative when braking).

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming an input out of range, ``threads`` below 1, or ``fz`` where the
            formula overflows.
        ~bikemodels.errors.BikemodelsError
            If a pressure is given to an MF 5.2 tyre.
        """
        kappa, fz = self._tyre._slip(kappa), self._tyre._load(fz)
        if self.version == "5.2":
            if pressure is not None:
                raise BikemodelsError("MF 5.2 has no inflation-pressure terms")
            k, f = np.broadcast_arrays(kappa, fz)
            pr = None
        else:
            k, f, pr = np.broadcast_arrays(kappa, fz, self._pressure(pressure))
        shape = k.shape
        k, f = k.ravel(), f.ravel()
        pr = None if pr is None else pr.ravel()
        out = _run(self.program, k, f, pr, self.p, threads)
        if k.size:
            self._check(f, pr, {"fx0": out})
        return out.reshape(shape)

    def _pressure(self, pressure):
        if pressure is None:
            return np.asarray(self.default_pressure, dtype=float)
        if self._nominal_only:
            raise ParameterError("NOMPRES", "missing from the tyre property file, and needed "
                                            "for a pressure")
        pressure = np.asarray(pressure, dtype=float)
        if not np.all(np.isfinite(pressure)) or np.any(pressure <= 0.0):
            raise ParameterError("pressure", "must be finite and positive [Pa]")
        return pressure


def _run(program, kappa, fz, pressure, p, threads):
    """The batched Fx0 over 1-D inputs, split over ``threads`` threads."""
    threads = int(threads)
    if threads < 1:
        raise ParameterError("threads", f"must be a positive integer, got {threads}")
    n = kappa.size
    if threads == 1 or n < 10_000:
        return _batch.fx0(program, kappa, fz, pressure, p)
    from concurrent.futures import ThreadPoolExecutor

    cuts = np.linspace(0, n, threads + 1).astype(int)
    parts = [slice(a, b) for a, b in zip(cuts[:-1], cuts[1:])]
    with ThreadPoolExecutor(threads) as pool:  # the loop releases the GIL
        chunks = pool.map(lambda s: _batch.fx0(program, kappa[s], fz[s],
                                               None if pressure is None else pressure[s], p),
                          parts)
        return np.concatenate(list(chunks))
