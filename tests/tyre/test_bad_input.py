"""Bad input to the tyre library: refused by name, never a NaN or a hang.

The same through ``bikemodels tyre``: tests/cli/test_tyre_bad_input.py.
"""
import math
import warnings

import numpy as np
import pytest

from bikemodels.errors import FileFormatError, ParameterError
from bikemodels.tyre import (BICYCLE_TYRE_PATH, MagicFormula, TyreFileWarning,
                             fit_mf_to_burckhardt, load_bicycle_tyre, parse_tir, read_tir)
from bikemodels.tyre.magic_formula import EXPECTED_KEYS, LOAD_LIMIT, SLIP_LIMIT
from bikemodels.tyre.native import NativeMagicFormula
from tests.paths import TIR_DIR
from tests.tyre.bad_files import VW, make_bad_files, replaced

MF61 = TIR_DIR / "briann92_mf61_example.tir"
COMPLETE = [BICYCLE_TYRE_PATH, VW, MF61, TIR_DIR / "chrono_335_65R22_5_G275MSA_60psi.tir"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Bad and odd tyre files, made once."""
    return make_bad_files(tmp_path_factory.mktemp("tyre_files"))


def test_default_slips_show_the_driving_peak():
    from bikemodels.tyre.cli import DEFAULT_KAPPA

    mf = MagicFormula(load_bicycle_tyre())
    kappa = np.linspace(-1.0, 1.0, 20001)
    fx = mf.fx0(kappa, 500.0)
    k_drive, k_brake = kappa[np.argmax(fx)], kappa[np.argmin(fx)]
    assert k_drive > 0 and k_brake < 0
    # a listed slip on each side past its peak, and one before it
    for peak in (k_drive, k_brake):
        listed = np.array(DEFAULT_KAPPA) * np.sign(peak)
        assert np.any(listed > abs(peak)) and np.any((listed > 0) & (listed < abs(peak)))


# --------------------------------------------------------------------- library
@pytest.fixture(scope="module")
def bike():
    return MagicFormula(load_bicycle_tyre())


def test_loads_and_slips_beyond_the_limits_are_refused_by_name(bike):
    limit = bike.load_limit()
    assert limit == LOAD_LIMIT * 500.0
    for call in (lambda: bike.fx0(-0.1, 1e200), lambda: bike.slip_stiffness(1e200),
                 lambda: bike.relaxation_length(1e200),
                 lambda: bike.my(1e200, 5.0), lambda: bike.fx0(-0.1, limit * 1.0001)):
        with pytest.raises(ParameterError, match="'fz'.*limit"):
            call()
    with pytest.raises(ParameterError, match="'kappa'"):
        bike.fx0(1e308, 500.0)
    with pytest.raises(ParameterError, match="'gamma'"):
        bike.fx0(-0.1, 500.0, gamma=4.0)


def test_at_the_limits_the_force_is_finite_and_saturates(bike):
    # At |kappa| = SLIP_LIMIT the Magic Formula is on its sliding asymptote:
    # with x = (1 - E) B k + E pi/2 (atan(B k) -> pi/2), atan(x) = pi/2 - 1/x + O(x^-3),
    # so Fx -> D sin(C (pi/2 - 1/x)) (E < 1); here x ~ 2000, the neglected terms ~1e-10.
    # The largest allowed load gives finite numbers too.
    c = bike.coefficients
    fz = np.array([0.0, 500.0, bike.load_limit()])
    fx = bike.fx0(np.array([-SLIP_LIMIT, SLIP_LIMIT])[:, None], fz[None, :])
    assert np.all(np.isfinite(fx))
    b = c["PKX1"] / (c["PCX1"] * c["PDX1"])  # Bx = Kxk / (C D) at FNOMIN (no load terms)
    x = (1.0 - c["PEX1"]) * b * SLIP_LIMIT + c["PEX1"] * np.pi / 2
    sliding = c["PDX1"] * 500.0 * np.sin(c["PCX1"] * (np.pi / 2 - 1.0 / x))
    assert fx[1, 1] == pytest.approx(sliding, rel=1e-6)
    assert fx[0, 1] == pytest.approx(-sliding, rel=1e-6)  # no shifts: odd


@pytest.mark.parametrize("key, value, words", [
    ("PKX3", 10.0, "overflow"),
    ("PKX3", 1e300, "limit"),
    ("PTX3", -50.0, "overflow"),
    ("PKX1", -20.0, "push forward"),
    ("PKX1", 0.0, "push forward"),
    ("PDX1", 1e300, "limit"),
    ("LMUX", 1e300, "limit"),
])
def test_coefficients_that_would_give_nan_or_a_wrong_sign_are_refused(bike, key, value, words):
    with pytest.raises(ParameterError, match=f"'{key}'.*{words}"):
        bike.with_coefficients(**{key: value})


def test_a_coefficient_from_a_file_is_refused_with_its_line():
    text = replaced(BICYCLE_TYRE_PATH.read_text(), "PKX3", "1e300")
    line = 1 + next(i for i, s in enumerate(text.splitlines()) if s.startswith("PKX3"))
    with pytest.raises(ParameterError, match=f"'PKX3'.*line {line}"):
        MagicFormula(parse_tir(text, "cut.tir"))


def test_a_load_where_the_file_has_no_friction_names_the_load():
    vw = MagicFormula(read_tir(VW))  # PDX2 < 0: mux = 0 near 14.7 x FNOMIN
    c = vw.coefficients
    zero = c["FNOMIN"] * (1.0 - c["PDX1"] / c["PDX2"])
    assert vw.fx0(-0.1, 0.99 * zero) < 0.0  # still braking just below
    with pytest.raises(ParameterError, match="parameter 'fz': friction mux"):
        vw.fx0(-0.1, 1.01 * zero)


def test_native_path_refuses_the_same_and_never_returns_nan(bike):
    native = NativeMagicFormula(bike)
    with pytest.raises(ParameterError, match="'fz'"):
        native.fx0(-0.1, 1e200)
    with pytest.raises(ParameterError, match="'kappa'"):
        native.fx0(np.nan, 500.0)
    mf61 = NativeMagicFormula(MagicFormula(read_tir(MF61)))  # no LONGITUDINAL_STIFFNESS
    with pytest.raises(ParameterError, match="LONGITUDINAL_STIFFNESS"):
        mf61.evaluate(-0.1, 1500.0)
    fx0, kxk = mf61.evaluate(-0.1, 1500.0, outputs=("fx0", "kxk"))
    assert np.isfinite(fx0) and kxk > 0
    with pytest.raises(ParameterError, match="'fz'"):
        NativeMagicFormula(MagicFormula(read_tir(VW))).fx0(-0.1, 60_000.0)


# --------------------------------------------------------------------- .tir files
def test_files_that_are_not_regular_are_refused_without_blocking(files):
    for name in ("fifo", "folder"):
        if name in files:
            with pytest.raises(FileFormatError, match="not a regular file|a directory"):
                read_tir(files[name])
    with pytest.raises(FileFormatError, match="MAX_TIR_BYTES"):
        read_tir(files["big"])
    with pytest.raises(FileFormatError, match="no such file"):
        read_tir(files["folder"] / "nope.tir")


@pytest.mark.parametrize("path", COMPLETE, ids=[p.name for p in COMPLETE])
def test_complete_files_load_without_a_warning(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error", TyreFileWarning)
        MagicFormula(read_tir(path))


def test_truncated_file_names_exactly_the_coefficients_that_fell_back(files):
    full, cut = read_tir(VW), parse_tir(files["truncated"].read_text(encoding="latin-1"), "cut.tir")
    lost = {k for k in EXPECTED_KEYS["5.2"] if full.has(k) and not cut.has(k)}
    assert {"PKX2", "PKX3", "PHX1", "PVX2", "PTX1"} <= lost  # the lines after the cut
    with pytest.warns(TyreFileWarning) as record:
        tyre = MagicFormula(cut)
    assert len(record) == 1
    message = str(record[0].message)
    named = {k for k in EXPECTED_KEYS["5.2"] if f"{k} = " in message}
    assert named == lost and set(tyre.defaulted) == lost
    assert tyre.fx0(-0.1, 1900.0) != pytest.approx(MagicFormula(full).fx0(-0.1, 1900.0),
                                                   rel=1e-3)  # why it matters
    with pytest.raises(FileFormatError, match="cut.tir.*PKX2"):
        MagicFormula(cut, strict=True)


# --------------------------------------------------------------------- fit
def test_fit_result_is_short_and_says_how_it_ended(bike):
    result = fit_mf_to_burckhardt(bike, "good", braking=True)
    assert result.success and result.max_error < 0.02  # good grip: 1.75 % (README: 1.1-2.1 % of peak over the grips)
    assert "maximum number of function evaluations" not in result.message
    text = repr(result)
    assert "\n" not in text and len(text) < 300 and "PKX1=" in text and "max_error=" in text
    assert math.isfinite(result.max_error)


def test_vertical_force_refuses_overflow_by_name():
    from bikemodels.tyre import vertical_force

    assert vertical_force(0.0025, 0.1, 200e3, 1e3)[0] == pytest.approx(600.0)
    with pytest.raises(ParameterError, match="'deflection'"):
        vertical_force(1e300, 1e300, 1e10, 1e10)  # would be inf


def test_slip_rate_refuses_overflow_by_name(bike):
    from bikemodels.tyre import TransientSlip

    slip = TransientSlip(bike)
    assert np.isfinite(slip.rate(-0.05, 5.0, 0.3, 500.0))
    with pytest.raises(ParameterError, match="'vx'"):
        slip.rate(-0.9, 1e308, 1e308, 500.0)
