"""Benchmark: Magic Formula Fx0 at 1e6 (kappa, Fz) points.

Run standalone from the checkout root: ``.venv/bin/python -m bench.bench_tyre``.

Compares, in one process and on the same points (the shipped bicycle tyre):
  library   bikemodels.tyre.MagicFormula.fx0 (input checks, all MF 5.2 terms)
  numpy     a plain, straightforward numpy transcription of eqs. 4.E9-4.E18
  installed NativeMagicFormula.fx0: generated/tyre_mf_batch.c, Fx0 only,
            every coefficient an argument, one C loop over the points without
            the GIL, vectorised with glibc's SIMD libm where GCC and glibc
            allow (AVX-512/AVX2 chosen at load time); also with threads=2, and
            evaluate(): generated/tyre_mf.c, Fx0, Kxk and sigma per point
  lambdify  sympy.lambdify of codegen/tyre_mf.py's expression (numpy backend),
            once with the coefficients as arguments (what the installed C
            evaluates) and once with this tyre's numbers folded in (its zero
            terms, e.g. PKX3 = 0 and the exp, vanish)
  C         the folded expression printed as C99 and compiled, called once
            per point through a C loop
and prints the best of a few repeats, the ratios and the largest differences.
"""
from __future__ import annotations

import ctypes
import os
import platform
import subprocess
import sysconfig
import tempfile
import time
from pathlib import Path

import numpy as np

from bench.installed import require_installed_package

N = 1_000_000
REPEATS = 5


def plain_numpy_fx0(kappa, fz, c):
    """Eqs. 4.E9-4.E18 (MF 5.2, gamma = 0), nothing else."""
    fz0 = c["LFZO"] * c["FNOMIN"]
    dfz = (fz - fz0) / fz0
    cx = c["PCX1"] * c["LCX"]
    dx = (c["PDX1"] + c["PDX2"] * dfz) * c["LMUX"] * fz
    kxk = fz * (c["PKX1"] + c["PKX2"] * dfz) * np.exp(c["PKX3"] * dfz) * c["LKX"]
    bx = kxk / (cx * dx + 1e-9)
    shx = (c["PHX1"] + c["PHX2"] * dfz) * c["LHX"]
    svx = fz * (c["PVX1"] + c["PVX2"] * dfz) * c["LVX"] * c["LMUX"]
    kx = kappa + shx
    ex = np.minimum((c["PEX1"] + c["PEX2"] * dfz + c["PEX3"] * dfz ** 2)
                    * (1 - c["PEX4"] * np.sign(kx)) * c["LEX"], 1.0)
    bk = bx * kx
    return dx * np.sin(cx * np.arctan(bk - ex * (bk - np.arctan(bk)))) + svx


def best_time(function, repeats=REPEATS):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return min(times), result


def compiled_c(expression, kappa_symbol, fz_symbol, coefficients=()):
    """Compile the expression into a C loop over the points, the coefficients
    (symbols) read from an array p; None if no compiler is available."""
    import sympy as sm

    body = sm.ccode(expression)
    unpack = "".join(f"    const double {c} = p[{i}];\n" for i, c in enumerate(coefficients))
    source = (
        "#include <math.h>\n"
        + f"static inline double fx0(double {kappa_symbol}, double {fz_symbol}, const double *p) {{\n"
        + unpack + f"    return {body};\n}}\n"
        "void fx0_many(const double *restrict k, const double *restrict f, const double *restrict p,\n"
        "              double *restrict out, long n) {\n"
        + "    for (long i = 0; i < n; ++i) out[i] = fx0(k[i], f[i], p);\n}\n")
    folder = Path(tempfile.mkdtemp(prefix="bench_tyre_"))
    (folder / "fx0.c").write_text(source)
    compiler = (sysconfig.get_config_var("CC") or "cc").split()[0]
    flags = ["-std=c99", "-O3", "-fno-math-errno"]
    try:
        subprocess.run([compiler, *flags, "-shared", "-fPIC", "-o", str(folder / "fx0.so"),
                        str(folder / "fx0.c"), "-lm"], check=True, capture_output=True)
    except (OSError, subprocess.CalledProcessError) as exc:
        print(f"C: not measured ({exc})")
        return None
    function = ctypes.CDLL(str(folder / "fx0.so")).fx0_many
    pointer = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
    function.argtypes = [pointer, pointer, pointer, pointer, ctypes.c_long]
    return function


def main():
    require_installed_package()
    # imported after the check, so a missing build is named with its cure
    from bikemodels.tyre import MagicFormula, load_bicycle_tyre

    rng = np.random.default_rng(1)
    kappa = rng.uniform(-1.0, 1.0, N)
    fz = rng.uniform(50.0, 1500.0, N)
    tyre = MagicFormula(load_bicycle_tyre())
    c = tyre.coefficients

    rows = []
    t_lib, fx_lib = best_time(lambda: tyre.fx0(kappa, fz))
    rows.append(("library (MagicFormula.fx0)", t_lib, 0.0))
    t_np, fx_np = best_time(lambda: plain_numpy_fx0(kappa, fz, c))
    rows.append(("plain numpy", t_np, np.max(np.abs(fx_np - fx_lib))))
    from bikemodels.tyre.native import NativeMagicFormula

    generated = NativeMagicFormula(tyre)
    t_gen, fx_gen = best_time(lambda: generated.fx0(kappa, fz))
    rows.append(("installed: NativeMagicFormula.fx0", t_gen, np.max(np.abs(fx_gen - fx_lib))))
    t_two, fx_two = best_time(lambda: generated.fx0(kappa, fz, threads=2))
    rows.append(("installed, threads=2", t_two, np.max(np.abs(fx_two - fx_lib))))
    t_row, fx_row = best_time(lambda: generated.evaluate(kappa, fz)[0])
    rows.append(("installed, per point (Fx0, Kxk, sigma)", t_row, np.max(np.abs(fx_row - fx_lib))))

    try:
        import sympy as sm

        from codegen import tyre_mf

        k, f = sm.symbols("kappa fz", real=True)
        # As generated/tyre_mf.c has them: every coefficient an argument.
        slots = tyre_mf.coefficient_symbols(list(generated.keys))
        general = sm.lambdify((k, f, *slots.values()),
                              tyre_mf.fx0_expression(k, f, slots, tyre.version), "numpy")
        t_gen_l, fx_gen_l = best_time(lambda: general(kappa, fz, *generated.p))
        rows.append(("lambdify, coefficients as args", t_gen_l, np.max(np.abs(fx_gen_l - fx_lib))))
        # The coefficients folded in as numbers: this tyre's zero terms vanish.
        expression = tyre_mf.fx0_expression(k, f, c, tyre.version)
        lambdified = sm.lambdify((k, f), expression, "numpy")
        t_sym, fx_sym = best_time(lambda: lambdified(kappa, fz))
        rows.append(("lambdify, this tyre's numbers", t_sym, np.max(np.abs(fx_sym - fx_lib))))
        native = compiled_c(expression, k, f)
        none = np.zeros(1)
        if native is not None:
            out = np.empty(N)
            t_c, _ = best_time(lambda: native(kappa, fz, none, out, N))
            rows.append(("C of this tyre's numbers", t_c, np.max(np.abs(out - fx_lib))))
    except ImportError as exc:
        print(f"sympy forms not measured: {exc}")

    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"Fx0 of the shipped bicycle tyre at {N:.0e} random (kappa, Fz) points, "
          f"best of {REPEATS}")
    print(f"machine: {os.cpu_count()} CPUs, load average {load}; python "
          f"{platform.python_version()}, numpy {np.__version__}")
    width = max(len(name) for name, _, _ in rows) + 2
    print(f"{'implementation':<{width}s}{'time [ms]':>10s}{'ns/point':>10s}{'vs numpy':>10s}"
          f"{'vs installed':>14s}{'max |diff| [N]':>16s}")
    for name, seconds, diff in rows:
        print(f"{name:<{width}s}{1e3 * seconds:10.1f}{1e9 * seconds / N:10.1f}"
              f"{seconds / t_np:10.2f}{seconds / t_gen:14.2f}{diff:16.3g}")


if __name__ == "__main__":
    main()
