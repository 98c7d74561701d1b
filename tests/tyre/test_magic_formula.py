"""Magic Formula Fx0, slip stiffness, relaxation length and My.

Reference numbers: ``tests/data/tir/SOURCES.md`` (computed independently
from the same equations, gamma = 0, LMUX = 1, eps_x = 1e-9) and hand
arithmetic on the file coefficients. Properties: Fx0(-SHx) = SVx, the slope
there is Kxk, the peak is Dx + SVx when Cx > 1, odd symmetry without shifts.
"""

import numpy as np
import pytest

from bikemodels.errors import ParameterError
from bikemodels.tyre import MagicFormula, read_tir
from tests.paths import TIR_DIR

GOODYEAR = TIR_DIR / "chrono_335_65R22_5_G275MSA_60psi.tir"
VW = TIR_DIR / "chrono_mf_185_80R14.tir"
MF61 = TIR_DIR / "briann92_mf61_example.tir"


@pytest.fixture(scope="module")
def vw():
    return MagicFormula(read_tir(VW))


@pytest.fixture(scope="module")
def goodyear():
    return MagicFormula(read_tir(GOODYEAR))


@pytest.fixture(scope="module")
def mf61():
    return MagicFormula(read_tir(MF61))


# SOURCES.md table: file, Fz, mu_x, Kxk, Bx, Cx, Ex, Fx0(-0.1), peak kappa, peak Fx0,
# Fx0(-1), sigma_kappa.
SOURCES = [
    (VW, 3800, 1.09000, 74985.4, 11.6146, 1.5587, 0.2740, -3986.3, -0.152, -4142.0,
     -3161.8, 0.71519),
    (VW, 1900, 1.12966, 35149.5, 10.5064, 1.5587, 0.2415, -2024.2, -0.165, -2146.4,
     -1653.2, 0.36429),
    (GOODYEAR, 21674, 0.93385, 164702.9, 5.8124, 1.4000, -5.8966, -17341.5, -0.164, -20240.2,
     -16881.8, 0.0),
    (GOODYEAR, 10837, 0.95574, 87386.4, 6.0265, 1.4000, -2.4385, -8117.0, -0.205, -10357.3,
     -8843.7, 0.0),
]


@pytest.mark.parametrize("path, fz, mux, kxk, bx, cx, ex, fx_01, k_peak, fx_peak, fx_1, sigma",
                         SOURCES, ids=[f"{s[0].stem}-{s[1]}" for s in SOURCES])
def test_sources_md_reference_values(path, fz, mux, kxk, bx, cx, ex, fx_01, k_peak, fx_peak,
                                     fx_1, sigma):
    tyre = MagicFormula(read_tir(path))
    t = tyre.terms(-0.1, fz)
    assert t.mux == pytest.approx(mux, abs=5e-6)
    assert t.kxk == pytest.approx(kxk, abs=0.05)
    assert t.bx == pytest.approx(bx, abs=5e-5)
    assert t.cx == pytest.approx(cx, abs=5e-5)
    assert t.ex == pytest.approx(ex, abs=5e-5)
    assert t.fx0 == pytest.approx(fx_01, abs=0.05)
    assert tyre.fx0(-1.0, fz) == pytest.approx(fx_1, abs=0.05)
    kappa = -np.arange(1, 1001) * 1e-3  # the scan SOURCES.md used
    fx = tyre.fx0(kappa, fz)
    assert kappa[np.argmin(fx)] == pytest.approx(k_peak, abs=1e-9)
    assert fx.min() == pytest.approx(fx_peak, abs=0.05)
    assert tyre.relaxation_length(fz) == pytest.approx(sigma, abs=5e-6)


@pytest.mark.parametrize("fz, shx, svx", [
    # chrono_mf_185_80R14.tir: FNOMIN 3800, LFZO = LHX = LVX = LMUX = 1,
    # PHX1 -0.001779, PHX2 0.00021808, PVX1 -9.9052e-6, PVX2 -2.8568e-5;
    # dfz = Fz / FNOMIN - 1, SHx = PHX1 + PHX2 dfz, SVx = Fz (PVX1 + PVX2 dfz) (4.E17-18)
    (3800.0, -0.001779, 3800.0 * -9.9052e-6),
    (1900.0, -0.001779 - 0.5 * 0.00021808, 1900.0 * (-9.9052e-6 + 0.5 * 2.8568e-5)),
])
def test_shifts_by_hand_arithmetic(vw, fz, shx, svx):
    """The curve passes through (-SHx, SVx) with the shifts worked out by hand
    from the file (a shift of the wrong sign moves Fx there by ~2 Kxk SHx = 270 N)."""
    assert float(vw.terms(0.0, fz).shx) == pytest.approx(shx, rel=1e-14)
    assert vw.fx0(-shx, fz) == pytest.approx(svx, abs=1e-9 * fz)


@pytest.mark.parametrize("which, fz", [("vw", 3800.0), ("vw", 1500.0), ("vw", 6000.0),
                                       ("goodyear", 15000.0), ("mf61", 900.0)])
def test_force_at_minus_shx_is_svx_and_slope_is_kxk(request, which, fz):
    tyre = request.getfixturevalue(which)
    t = tyre.terms(0.0, fz)
    k0 = -float(t.shx)
    if which == "vw":
        assert k0 != 0.0 and float(t.svx) != 0.0  # the shifts are really exercised
    assert tyre.fx0(k0, fz) == pytest.approx(float(t.svx), abs=1e-9 * fz)
    h = 1e-6
    slope = (tyre.fx0(k0 + h, fz) - tyre.fx0(k0 - h, fz)) / (2 * h)
    assert slope == pytest.approx(float(tyre.slip_stiffness(fz)), rel=1e-6)


@pytest.mark.parametrize("which, fz", [("vw", 3800.0), ("vw", 2500.0), ("goodyear", 21674.0),
                                       ("mf61", 1500.0)])
def test_peak_is_dx_plus_svx_when_cx_above_one(request, which, fz):
    tyre = request.getfixturevalue(which)
    t = tyre.terms(0.0, fz)
    assert t.cx > 1.0
    kappa = np.linspace(-1.0, 1.0, 400001)
    fx = tyre.fx0(kappa, fz)
    assert fx.max() == pytest.approx(float(t.dx + t.svx), rel=1e-8)  # driving: +Dx
    assert fx.min() == pytest.approx(float(-t.dx + t.svx), rel=1e-8)  # braking: -Dx


def test_odd_symmetry_when_shifts_vanish(goodyear, mf61):
    kappa = np.linspace(0.0, 1.0, 101)
    for tyre, fz in ((goodyear, 18000.0), (mf61, 1200.0)):
        np.testing.assert_allclose(tyre.fx0(-kappa, fz), -tyre.fx0(kappa, fz), rtol=1e-14,
                                   atol=1e-12)


def test_pex4_breaks_the_symmetry(vw):
    # The VW file has PEX4 != 0 and shifts: not odd (the previous test can fail).
    assert abs(vw.fx0(-0.3, 3800.0) + vw.fx0(0.3, 3800.0)) > 1.0


def test_broadcasting_and_shapes(vw):
    kappa = np.linspace(-1, 1, 7)
    fz = np.array([1000.0, 3800.0])
    grid = vw.fx0(kappa[None, :], fz[:, None])
    assert grid.shape == (2, 7)
    np.testing.assert_allclose(grid[1], vw.fx0(kappa, 3800.0))
    assert np.ndim(vw.fx0(-0.1, 3800.0)) == 0


def test_lifted_wheel_gives_zero_force(vw):
    np.testing.assert_array_equal(vw.fx0(np.array([-1.0, -0.1, 0.2]), 0.0), 0.0)
    np.testing.assert_array_equal(vw.fx0(-0.1, -50.0), 0.0)  # negative load: clipped to 0
    assert vw.slip_stiffness(0.0) == 0.0


@pytest.mark.parametrize("name, kwargs", [
    ("kappa", dict(kappa=np.array([-0.1, np.nan]), fz=1000.0)),
    ("fz", dict(kappa=-0.1, fz=np.inf)),
    ("lmux", dict(kappa=-0.1, fz=1000.0, lmux=np.nan)),
    ("lmux", dict(kappa=-0.1, fz=1000.0, lmux=0.0)),
    ("pressure", dict(kappa=-0.1, fz=1000.0, pressure=2e5)),  # MF 5.2: no pressure terms
])
def test_bad_inputs_raise_naming_the_parameter(vw, name, kwargs):
    with pytest.raises(ParameterError, match=f"'{name}'"):
        vw.fx0(**kwargs)


def test_lmux_scales_the_peak_linearly_in_52(vw):
    kappa = np.linspace(-1, 0, 20001)
    peak = -vw.fx0(kappa, 3800.0).min()
    wet = -vw.fx0(kappa, 3800.0, lmux=0.5).min()
    svx = float(vw.terms(0.0, 3800.0).svx)
    assert wet - 0.5 * svx == pytest.approx(0.5 * (peak - svx), rel=1e-6)
    same = vw.with_scaling(LMUX=0.5)
    assert same.fx0(-0.2, 3800.0) == pytest.approx(vw.fx0(-0.2, 3800.0, lmux=0.5), rel=1e-15)


def test_mf61_pressure_terms(mf61):
    # dpi = (p - NOMPRES)/NOMPRES = 0.5 at 150 kPa; (1 + PPX3 dpi + PPX4 dpi^2) scales Dx and
    # (1 + PPX1 dpi + PPX2 dpi^2) scales Kxk (Pacejka 4.E13, 4.E15).
    tyre = mf61.with_coefficients(PPX1=0.2, PPX2=-0.1, PPX3=-0.3, PPX4=0.2)
    nominal, high = tyre.terms(-0.1, 1500.0, pressure=1e5), tyre.terms(-0.1, 1500.0, pressure=1.5e5)
    assert high.dx / nominal.dx == pytest.approx(1 - 0.3 * 0.5 + 0.2 * 0.25, rel=1e-14)
    assert high.kxk / nominal.kxk == pytest.approx(1 + 0.2 * 0.5 - 0.1 * 0.25, rel=1e-14)
    assert nominal.kxk == pytest.approx(1500 * 20, rel=1e-14)  # PKX1 = 20 at FNOMIN
    assert tyre.fx0(-0.1, 1500.0) == tyre.fx0(-0.1, 1500.0, pressure=1e5)  # default: NOMPRES


def test_mf61_degressive_friction_in_svx(mf61):
    # MF 6.x scales SVx by LMUX' = 10 LMUX / (1 + 9 LMUX) (4.E8), MF 5.2 by LMUX.
    tyre = mf61.with_coefficients(PVX1=0.05)
    t = tyre.terms(0.0, 1500.0, lmux=0.5)
    assert float(t.svx) == pytest.approx(1500 * 0.05 * 5 / 5.5, rel=1e-14)
    vw = MagicFormula(read_tir(VW))
    t52 = vw.terms(0.0, 3800.0, lmux=0.5)
    assert float(t52.svx) == pytest.approx(3800 * (-9.9052e-6) * 0.5, rel=1e-12)


def test_lmuv_needs_the_speed(mf61):
    tyre = mf61.with_coefficients(LMUV=0.5)
    with pytest.raises(ParameterError, match="'vx'"):
        tyre.fx0(-0.1, 1500.0)
    # LMUX* = LMUX / (1 + LMUV Vs/V0), Vs = |kappa| |Vx| = 1 m/s, V0 = LONGVL = 10 m/s
    slow = tyre.terms(-0.1, 1500.0, vx=10.0)
    assert float(slow.mux) == pytest.approx(float(mf61.terms(-0.1, 1500.0).mux) / 1.05, rel=1e-14)


def test_relaxation_length_follows_mfeval_not_chrono(vw):
    # Away from FNOMIN the PTX3 sign matters: MFeval exp(-PTX3 dfz), Chrono exp(+PTX3 dfz).
    fz, ptx1, ptx2, ptx3, r0, fz0 = 7600.0, 1.9021, -0.0014739, 0.03631, 0.376, 3800.0
    dfz = (fz - fz0) / fz0
    mfeval = fz * (ptx1 + ptx2 * dfz) * np.exp(-ptx3 * dfz) * r0 / fz0
    chrono = fz * (ptx1 + ptx2 * dfz) * np.exp(+ptx3 * dfz) * r0 / fz0
    assert vw.relaxation_length(fz) == pytest.approx(mfeval, rel=1e-14)
    assert abs(mfeval - chrono) > 0.05  # they really differ, by 7 %


def test_mf61_relaxation_length_is_kxk_over_cx(mf61):
    with pytest.raises(ParameterError, match="LONGITUDINAL_STIFFNESS"):
        mf61.relaxation_length(1500.0)  # empty [STRUCTURAL]
    tyre = mf61.with_coefficients(LONGITUDINAL_STIFFNESS=3e5, PCFX1=0.1)
    assert tyre.relaxation_length(1500.0) == pytest.approx(1500 * 20 / 3e5, rel=1e-14)
    # Fz = 3000 N: dfz = 1, Kxk = 3000 (20 + 10), Cx = 3e5 (1 + 0.1)
    assert tyre.relaxation_length(3000.0) == pytest.approx(3000 * 30 / 3.3e5, rel=1e-14)


def test_rolling_resistance_moment_52(vw):
    # QSY1 = 0.01, R0 = 0.376 m, QSY2..4 = 0: My = -QSY1 R0 Fz rolling forward.
    assert vw.my(3800.0, 10.0) == pytest.approx(-0.01 * 0.376 * 3800.0, rel=1e-14)
    assert vw.my(3800.0, -10.0) == pytest.approx(+0.01 * 0.376 * 3800.0, rel=1e-14)
    assert vw.my(3800.0, 10.0, vr=0.0) == 0.0  # a locked wheel does not roll
    assert vw.my(0.0, 10.0) == 0.0
    # smooth through standstill: continuous at +-v_low (VXLOW = 1), odd, bounded
    v = np.linspace(-2, 2, 4001)
    my = vw.my(3800.0, v)
    assert np.all(np.abs(np.diff(my)) < 0.02 * 14.288)
    np.testing.assert_allclose(my, -my[::-1], atol=1e-12)


def test_rolling_resistance_moment_61(mf61):
    tyre = mf61.with_coefficients(QSY1=0.01, QSY7=0.9)
    with pytest.raises(ParameterError, match="UNLOADED_RADIUS"):
        tyre.my(1500.0, 10.0)
    tyre = tyre.with_coefficients(UNLOADED_RADIUS=0.3)
    # My = -R0 Fz0 QSY1 (Fz/Fz0)^QSY7
    assert tyre.my(3000.0, 10.0) == pytest.approx(-0.3 * 1500 * 0.01 * 2 ** 0.9, rel=1e-14)


def test_missing_required_coefficient_is_named():
    with pytest.raises(ParameterError, match="'PKX1'"):
        MagicFormula.from_coefficients({"FNOMIN": 500, "PCX1": 1.6, "PDX1": 1.2}, "5.2")
    with pytest.raises(ParameterError, match="'PCX1'"):
        MagicFormula.from_coefficients({"FNOMIN": 500, "PCX1": -1, "PDX1": 1.2, "PKX1": 20},
                                       "5.2")
    with pytest.raises(ParameterError, match="'LMUX'"):
        MagicFormula.from_coefficients({"FNOMIN": 500, "PCX1": 1.6, "PDX1": 1.2, "PKX1": 20},
                                       "5.2").with_scaling(LMUX=-1)


def test_unknown_coefficient_is_refused():
    with pytest.raises(ParameterError, match="'PDX11'"):
        MagicFormula.from_coefficients({"FNOMIN": 500, "PCX1": 1.6, "PDX1": 1.2, "PKX1": 20,
                                        "PDX11": 0.1}, "5.2")


def test_runtime_imports_neither_sympy_nor_scipy_up_front(tmp_path, subprocess_env):
    import subprocess
    import sys

    code = ("import sys, bikemodels.tyre, bikemodels.tyre.cli; "
            "bad = [m for m in ('sympy', 'scipy', 'matplotlib') if m in sys.modules]; "
            "assert not bad, bad")
    # cwd away from the checkout, so the installed package is what imports
    subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path, env=subprocess_env)
