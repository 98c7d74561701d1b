"""The sympy forms in codegen/tyre_mf.py equal the numpy runtime to 1e-12,
for MF 5.2 and MF 6.1, and compile to C that gives the same numbers."""
import ctypes
import subprocess
import sysconfig

import numpy as np
import pytest
import sympy as sm

from bikemodels.tyre import MagicFormula, TransientSlip, load_bicycle_tyre, read_tir

from codegen import tyre_mf
from tests.paths import TIR_DIR

KAPPA, FZ, P, VX, VSX, VR, FX, KT = sm.symbols("kappa fz p vx vsx vr fx kappa_t", real=True)


def _mf52():
    return MagicFormula(read_tir(TIR_DIR / "chrono_mf_185_80R14.tir"))  # shifts and PEX4 != 0


def _mf61():
    # The MF 6.1 sample has no pressure, shift or structural terms: add some so that
    # every MF 6.1 path (dpi, LMUX', PCFX, QSY5..8) is exercised.
    base = MagicFormula(read_tir(TIR_DIR / "briann92_mf61_example.tir"))
    return base.with_coefficients(
        PPX1=0.15, PPX2=-0.05, PPX3=-0.2, PPX4=0.1, PVX1=0.02, PVX2=-0.01, PHX1=0.004,
        PHX2=0.001, PEX2=0.2, PEX4=0.05, PKX3=0.3, LMUX=0.7, UNLOADED_RADIUS=0.3,
        LONGITUDINAL_STIFFNESS=3e5, PCFX1=0.1, PCFX2=0.02, PCFX3=0.3, QSY1=0.01, QSY2=0.02,
        QSY5=0.1, QSY6=0.05, QSY7=0.9, QSY8=-0.4, LMUV=0.3)


CASES = [("5.2", _mf52, None), ("6.1", _mf61, 1.6e5)]


def _grid(tyre):
    fz0 = tyre.coefficients["FNOMIN"]
    return np.meshgrid(np.linspace(-1.0, 1.0, 161), np.linspace(0.0, 2.5 * fz0, 26))


def _close(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.max(np.abs(b)))


@pytest.mark.parametrize("version, make, pressure", CASES, ids=[c[0] for c in CASES])
def test_fx0_with_numeric_coefficients(version, make, pressure):
    tyre = make()
    k, f = _grid(tyre)
    p = None if pressure is None else P
    expr = tyre_mf.fx0_expression(KAPPA, FZ, tyre.coefficients, version, pressure=p, vx=VX)
    assert expr.free_symbols <= {KAPPA, FZ, P, VX}
    fn = sm.lambdify((KAPPA, FZ, P, VX), expr, "numpy")
    _close(fn(k, f, pressure, 7.0), tyre.fx0(k, f, pressure=pressure, vx=7.0))


@pytest.mark.parametrize("version, make, pressure", CASES, ids=[c[0] for c in CASES])
def test_fx0_with_symbolic_coefficients(version, make, pressure):
    tyre = make()
    values = {key: v for key, v in tyre.coefficients.items() if v is not None}
    symbols = tyre_mf.coefficient_symbols(values)
    p = None if pressure is None else P
    expr = tyre_mf.fx0_expression(KAPPA, FZ, symbols, version, pressure=p, vx=VX)
    args = sorted(expr.free_symbols - {KAPPA, FZ, P, VX}, key=str)
    assert "LMUX" in map(str, args) and "PDX1" in map(str, args)
    fn = sm.lambdify([KAPPA, FZ, P, VX, *args], expr, "numpy")
    k, f = _grid(tyre)
    _close(fn(k, f, pressure, 7.0, *[values[str(a)] for a in args]),
           tyre.fx0(k, f, pressure=pressure, vx=7.0))


def test_default_pressure_is_the_files_inflation_pressure():
    tyre = _mf61().with_coefficients(INFLPRES=1.3e5)
    expr = tyre_mf.fx0_expression(KAPPA, FZ, tyre.coefficients, "6.1", vx=VX)
    k, f = _grid(tyre)
    fn = sm.lambdify((KAPPA, FZ, VX), expr, "numpy")
    _close(fn(k, f, 7.0), tyre.fx0(k, f, vx=7.0))
    _close(fn(k, f, 7.0), tyre.fx0(k, f, pressure=1.3e5, vx=7.0))
    my = sm.lambdify((FZ, VX), tyre_mf.my_expression(FZ, VX, 0, tyre.coefficients, "6.1"))
    assert my(900.0, 5.0) == pytest.approx(tyre.my(900.0, 5.0), rel=1e-12)


def test_grip_knob_kept_as_a_symbol():
    tyre = MagicFormula(load_bicycle_tyre())
    lmux = sm.Symbol("LMUX", positive=True)
    expr = tyre_mf.fx0_expression(KAPPA, FZ, dict(tyre.coefficients, LMUX=lmux), "5.2")
    fn = sm.lambdify((KAPPA, FZ, lmux), expr, "numpy")
    k, f = _grid(tyre)
    for value in (1.0, 0.69, 0.16):
        _close(fn(k, f, value), tyre.fx0(k, f, lmux=value))


@pytest.mark.parametrize("version, make, pressure", CASES, ids=[c[0] for c in CASES])
def test_slip_stiffness_relaxation_length_and_my(version, make, pressure):
    tyre = make()
    c = tyre.coefficients
    p = None if pressure is None else P
    fz = np.linspace(0.0, 2.5 * c["FNOMIN"], 51)
    kxk = sm.lambdify((FZ, P), tyre_mf.slip_stiffness_expression(FZ, c, version, p), "numpy")
    _close(kxk(fz, pressure) + 0 * fz, tyre.slip_stiffness(fz, pressure))
    sigma = sm.lambdify((FZ, P), tyre_mf.relaxation_length_expression(FZ, c, version, p), "numpy")
    _close(sigma(fz, pressure) + 0 * fz, tyre.relaxation_length(fz, pressure))
    my = sm.lambdify((FZ, VX, FX, VR, P),
                     tyre_mf.my_expression(FZ, VX, FX, c, version, vr=VR, pressure=p,
                                           v_low=c["VXLOW"] or 1.0), "numpy")
    f, v = np.meshgrid(fz, np.linspace(-3.0, 3.0, 61))
    fx = 0.3 * f * np.sin(v)
    vr = 0.8 * v - 0.1
    _close(my(f, v, fx, vr, pressure), tyre.my(f, v, fx, vr=vr, pressure=pressure))


def test_transient_slip_rate_and_effective_slip():
    tyre = MagicFormula(load_bicycle_tyre())
    model = TransientSlip(tyre)
    c = tyre.coefficients
    rate = sm.lambdify((KT, VX, VSX, FZ), tyre_mf.transient_slip_rate_expression(
        KT, VX, VSX, FZ, c, "5.2", v_low=model.v_low, sigma_min=model.sigma_min), "numpy")
    slip = sm.lambdify((KT, VX, VSX), tyre_mf.effective_slip_expression(
        KT, VX, VSX, model.v_low, model.low_speed_damping), "numpy")
    kinematic = sm.lambdify((VX, VSX), tyre_mf.kinematic_slip_expression(VX, VSX, model.v_low))
    kt, vx, vsx, fz = np.meshgrid(np.linspace(-1.0, 0.5, 16), np.array([-2.0, 0.0, 0.4, 1.0, 6.0]),
                                  np.array([-0.5, 0.0, 0.3, 2.0]), np.array([0.0, 300.0, 900.0]))
    with np.errstate(divide="ignore", invalid="ignore"):  # numpy.select evaluates every branch
        generated = rate(kt, vx, vsx, fz), slip(kt, vx, vsx), kinematic(vx, vsx)
    _close(generated[0], model.rate(kt, vx, vsx, fz))
    _close(generated[1], model.effective_slip(kt, vx, vsx))
    _close(generated[2], model.steady_state(vx, vsx))


def test_generated_c_evaluates_the_same(tmp_path):
    # What a generated model does: the expression printed as C99, compiled, called natively.
    tyre = MagicFormula(load_bicycle_tyre())
    expr = tyre_mf.fx0_expression(KAPPA, FZ, tyre.coefficients, "5.2")
    source = tmp_path / "tyre_fx0.c"
    source.write_text("#include <math.h>\n"
                      f"double tyre_fx0(double kappa, double fz) {{ return {sm.ccode(expr)}; }}\n")
    library = tmp_path / "libtyre_fx0.so"
    compiler = (sysconfig.get_config_var("CC") or "cc").split()[0]
    subprocess.run([compiler, "-std=c99", "-O2", "-shared", "-fPIC", "-o", str(library),
                    str(source), "-lm"], check=True, capture_output=True)
    fx0 = ctypes.CDLL(str(library)).tyre_fx0
    fx0.restype, fx0.argtypes = ctypes.c_double, [ctypes.c_double, ctypes.c_double]
    k, f = _grid(tyre)
    native = np.vectorize(fx0)(k, f)
    _close(native, tyre.fx0(k, f))
