"""The tyre's generated C (generated/tyre_mf.c) equals the numpy Magic Formula."""

import numpy as np
import pytest

from bikemodels.errors import BikemodelsError
from bikemodels.tyre import MagicFormula, load_bicycle_tyre, read_tir
from bikemodels.tyre.native import NativeMagicFormula
from tests.paths import TIR_DIR as TIR

FILES = ["chrono_mf_185_80R14.tir", "chrono_335_65R22_5_G275MSA_60psi.tir",
         "briann92_mf61_example.tir"]


def _grid(tyre):
    fnom = tyre.coefficients["FNOMIN"]
    kappa, fz = np.meshgrid(np.linspace(-1.0, 1.0, 81), np.linspace(0.05, 2.5, 9) * fnom)
    return kappa, fz


def _close(a, b):
    assert np.all(np.abs(a - b) <= 1e-12 * np.maximum(np.abs(b), np.abs(b).max()))


@pytest.mark.parametrize("tyre", [load_bicycle_tyre()] + [read_tir(TIR / f) for f in FILES],
                         ids=["bicycle_47-622"] + FILES)
def test_generated_fx0_equals_numpy(tyre):
    mf = MagicFormula(tyre)
    native = NativeMagicFormula(mf)
    kappa, fz = _grid(mf)
    fx0, kxk = native.evaluate(kappa, fz, outputs=("fx0", "kxk"))
    _close(fx0, mf.fx0(kappa, fz))
    _close(kxk, mf.slip_stiffness(fz))


def test_generated_relaxation_length_and_grip_scaling():
    mf = MagicFormula(load_bicycle_tyre()).with_scaling(LMUX=0.4)
    native = NativeMagicFormula(mf)
    fz = np.linspace(50.0, 1500.0, 30)
    _close(native.evaluate(-0.1, fz)[2], mf.relaxation_length(fz))
    _close(native.fx0(-0.1, fz), mf.fx0(-0.1, fz))


def test_generated_mf61_pressure_terms():
    mf = MagicFormula(read_tir(TIR / "briann92_mf61_example.tir"))
    native = NativeMagicFormula(mf)
    kappa, fz = _grid(mf)
    for pressure in (0.8e5, 1.0e5, 1.3e5):
        _close(native.fx0(kappa, fz, pressure), mf.fx0(kappa, fz, pressure=pressure))


def test_generated_functions_refuse_what_they_do_not_model():
    mf = MagicFormula(load_bicycle_tyre())
    with pytest.raises(BikemodelsError, match="pressure"):
        NativeMagicFormula(mf).fx0(-0.1, 500.0, pressure=2e5)
    with pytest.raises(BikemodelsError, match="LMUV"):
        NativeMagicFormula(mf.with_scaling(LMUV=0.5))


def test_casadi_form_equals_the_c():
    from bikemodels.casadi_functions import casadi_functions

    mf = MagicFormula(load_bicycle_tyre())
    native = NativeMagicFormula(mf)
    f = casadi_functions("tyre_mf")["mf52"]
    for kappa, fz in [(-1.0, 300.0), (-0.12, 800.0), (0.05, 20.0), (-0.3, -5.0)]:
        got = np.array(f([kappa, fz], native.p)).ravel()
        want = np.array([x.item() for x in native.evaluate(kappa, fz)])
        assert np.allclose(got, want, rtol=1e-13, atol=1e-12)


@pytest.mark.parametrize("tyre", [load_bicycle_tyre()] + [read_tir(TIR / f) for f in FILES],
                         ids=["bicycle_47-622"] + FILES)
def test_batched_fx0_equals_the_per_point_c_and_numpy(tyre):
    # generated/tyre_mf_batch.c (SIMD libm where available: <= 4 ulp per call)
    # against generated/tyre_mf.c point by point and the numpy library.
    mf = MagicFormula(tyre)
    native = NativeMagicFormula(mf)
    kappa, fz = _grid(mf)
    batched = native.fx0(kappa, fz)
    assert batched.shape == kappa.shape
    _close(batched, native.evaluate(kappa, fz, outputs=("fx0",))[0])
    _close(batched, mf.fx0(kappa, fz))
    many_k = np.linspace(-1.0, 1.0, 20_001)  # enough points to be split over threads
    many_f = np.linspace(0.05, 2.5, 20_001) * mf.coefficients["FNOMIN"]
    _close(native.fx0(many_k, many_f, threads=2), native.fx0(many_k, many_f))
    if mf.version != "5.2":
        _close(native.fx0(kappa, fz, 1.3e5), mf.fx0(kappa, fz, pressure=1.3e5))


def test_batched_entry_point_checks_what_it_is_given():
    from bikemodels._native import tyre_mf_batch as batch

    native = NativeMagicFormula(MagicFormula(load_bicycle_tyre()))
    k, f = np.linspace(-1, 1, 101), np.full(101, 500.0)
    want = batch.fx0("mf52", k, f, None, native.p)
    bad = [
        (ValueError, dict(fz=f[:-1])),  # lengths differ: nothing is read past an end
        (ValueError, dict(p=native.p[:-1])),
        (ValueError, dict(kappa=k.reshape(1, -1))),
        (TypeError, dict(kappa=k + 0.5j)),  # complex is refused, not cut to its real part
        (ValueError, dict(pressure=f)),  # MF 5.2 has no pressure
        (KeyError, dict(name="mf99")),
    ]
    for error, change in bad:
        args = dict(name="mf52", kappa=k, fz=f, pressure=None, p=native.p) | change
        with pytest.raises(error):
            batch.fx0(args["name"], args["kappa"], args["fz"], args["pressure"], args["p"])
    readonly = np.broadcast_to(500.0, (101,))  # read-only, zero strides
    np.testing.assert_array_equal(batch.fx0("mf52", k, readonly, None, native.p), want)
    np.testing.assert_array_equal(batch.fx0("mf52", np.repeat(k, 2)[::2], f, None, native.p),
                                  want)  # not contiguous
    assert batch.fx0("mf52", k[:0], f[:0], None, native.p).shape == (0,)
