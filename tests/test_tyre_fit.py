"""Fitting the Magic Formula to Burckhardt curves over bicycle loads.

The issue asks for a fit within 2 % of peak over slip 0-1. A Magic Formula
without shifts is odd in kappa and cannot follow Burckhardt's bend at s = 0
(see bikemodels/tyre/fit.py), so the 2 % holds for the RMS error; the
largest error, near s = 0.02, stays below 6 %. Peak and sliding values are
checked against the curve's own characteristic numbers.
"""
import numpy as np
import pytest

from bikemodels.errors import ParameterError
from bikemodels.tyre import GRIPS, MagicFormula, fit_mf_to_burckhardt, grip_scaling
from bikemodels.tyre.fit import BICYCLE_LOADS, GRIP_KEYS

# A template with some load dependence; Burckhardt's curves have none, so the fit,
# which may vary PDX2 and PKX2 as well, must remove it to match at every load.
TEMPLATE = {"FNOMIN": 500.0, "PCX1": 1.6, "PDX1": 1.0, "PEX1": 0.0, "PKX1": 15.0,
            "PDX2": -0.05, "PKX2": 0.1}
KEYS = ("PCX1", "PDX1", "PEX1", "PKX1", "PDX2", "PKX2")
LOADS = (150.0, 500.0, 1200.0)


@pytest.fixture(scope="module")
def template():
    return MagicFormula.from_coefficients(TEMPLATE, "5.2")


def _characteristics(tyre, fz):
    kappa = -np.linspace(0.0, 1.0, 10001)
    mu = -tyre.fx0(kappa, fz) / fz
    return mu.max(), -kappa[mu.argmax()], mu[-1]


@pytest.mark.parametrize("grip", sorted(GRIPS))
def test_fit_reproduces_the_burckhardt_curve(template, grip):
    result = fit_mf_to_burckhardt(template, grip, keys=KEYS, fz=LOADS,
                                  kappa=np.linspace(-1.0, 0.0, 101))
    assert result.success
    assert set(result.coefficients) == set(KEYS)
    assert result.coefficients["PDX2"] == pytest.approx(0.0, abs=1e-3)
    curve = GRIPS[grip].curve
    s = np.linspace(0.0, 1.0, 1001)  # a finer grid than the fit used
    for fz in BICYCLE_LOADS:
        error = (result.tyre.fx0(-s, fz) / fz + curve.mu(s)) / curve.peak_mu
        assert np.sqrt(np.mean(error ** 2)) < 0.02
        assert np.max(np.abs(error)) < 0.06
        assert np.max(np.abs(error[s >= 0.1])) < 0.04  # around the peak and sliding
        peak, _, sliding = _characteristics(result.tyre, fz)
        assert peak == pytest.approx(GRIPS[grip].mu_adhesion, rel=0.02)
        assert sliding == pytest.approx(GRIPS[grip].mu_sliding, abs=0.05 * curve.peak_mu)
    assert result.rms_error < 0.02 and result.max_error < 0.06


def test_scaling_factors_turn_one_grip_into_another():
    base = MagicFormula.from_coefficients(TEMPLATE, "5.2")
    dry = fit_mf_to_burckhardt(base, "good", keys=KEYS, fz=LOADS).tyre
    factors = grip_scaling(dry, "worst")  # fitted: MagicFormula.from_coefficients has no file
    assert set(factors) == set(GRIP_KEYS)
    snowy = dry.with_scaling(**factors)
    peak, s_peak, _ = _characteristics(snowy, 500.0)
    assert peak == pytest.approx(0.19, rel=0.03)
    assert s_peak == pytest.approx(0.06, abs=0.01)
    assert factors["LMUX"] == pytest.approx(0.19 / 1.17, rel=0.05)  # the grip knob


def test_bad_fit_requests(template):
    with pytest.raises(ParameterError, match="'fz'"):
        fit_mf_to_burckhardt(template, "good", fz=[500.0, -1.0])
    with pytest.raises(ParameterError, match="'kappa'"):
        fit_mf_to_burckhardt(template, "good", kappa=[-0.5, 0.5])
    with pytest.raises(ParameterError, match="'grip'"):
        grip_scaling(template, "sticky")
    with pytest.raises(ParameterError, match="'surface'"):
        fit_mf_to_burckhardt(template, "lava")
