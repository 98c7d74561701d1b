"""Burckhardt curves: the closed forms, the published table, the four grips."""
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from bikemodels.errors import ParameterError
from bikemodels.tyre import GRIPS, SURFACES, Burckhardt, burckhardt_mu, from_characteristics

# s_peak, mu_peak, mu(1) of the Burckhardt (1993) rows as tabulated in Kiencke &
# Nielsen, Automotive Control Systems (2005): the round values the rows were
# built to give, to 3 decimals
TABLE = {
    "asphalt_dry": (0.170, 1.170, 0.760), "asphalt_wet": (0.131, 0.801, 0.510),
    "concrete_dry": (0.160, 1.090, 0.660), "cobblestone_dry": (0.400, 1.000, 0.700),
    "cobblestone_wet": (0.140, 0.380, 0.280), "snow": (0.060, 0.190, 0.130),
    "ice": (1.000, 0.050, 0.050),
}


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_closed_forms_match_a_numerical_maximum(name):
    curve = SURFACES[name]
    found = minimize_scalar(lambda s: -curve.mu(s), bounds=(0.0, 1.0), method="bounded",
                            options={"xatol": 1e-12})
    if curve.c3 > 0:
        assert curve.peak_slip == pytest.approx(found.x, abs=1e-6)
    assert curve.peak_mu == pytest.approx(-found.fun, rel=1e-9)
    assert curve.sliding_mu == pytest.approx(curve.mu(1.0), rel=1e-15)
    h = 1e-7
    assert (curve.mu(h) - curve.mu(0.0)) / h == pytest.approx(curve.initial_slope, rel=1e-4)


@pytest.mark.parametrize("name", sorted(TABLE))
def test_published_table(name):
    s_peak, mu_peak, mu_1 = TABLE[name]
    curve = SURFACES[name]
    assert round(curve.peak_slip, 3) == s_peak
    assert round(curve.peak_mu, 3) == mu_peak
    assert round(curve.sliding_mu, 3) == mu_1


def test_dry_asphalt_coefficients_and_values():
    assert burckhardt_mu(0.0, "asphalt_dry") == 0.0
    assert burckhardt_mu(0.5, "asphalt_dry") == pytest.approx(
        1.2801 * (1 - np.exp(-23.99 * 0.5)) - 0.52 * 0.5)
    np.testing.assert_allclose(burckhardt_mu(np.array([0.0, 1.0]), "good"), [0.0, 0.7601],
                               atol=1e-4)


@pytest.mark.parametrize("name", [n for n in SURFACES if SURFACES[n].c3 > 0])
def test_curve_from_its_three_characteristic_numbers(name):
    curve = SURFACES[name]
    back = from_characteristics(curve.peak_mu, curve.peak_slip, curve.sliding_mu)
    assert (back.c1, back.c2, back.c3) == pytest.approx((curve.c1, curve.c2, curve.c3),
                                                        rel=1e-9)


def test_grips_are_the_assumed_surfaces():
    assert {g: GRIPS[g].surface for g in GRIPS} == {
        "good": "asphalt_dry", "normal": "concrete_dry", "bad": "asphalt_wet",
        "worst": "cobblestone_wet"}
    good = GRIPS["good"]
    assert (good.mu_adhesion, good.critical_slip, good.mu_sliding) == pytest.approx(
        (1.170, 0.170, 0.760), abs=6e-4)
    assert GRIPS["worst"].curve.c2 == pytest.approx(33.708, rel=1e-9)
    order = [GRIPS[g].mu_adhesion for g in ("good", "normal", "bad", "worst")]
    assert order == sorted(order, reverse=True)


@pytest.mark.parametrize("call, name", [
    (lambda: SURFACES["snow"].mu(1.2), "s"),
    (lambda: SURFACES["snow"].mu(np.nan), "s"),
    (lambda: Burckhardt(-1.0, 2.0, 0.1), "c1"),
    (lambda: from_characteristics(1.0, 1.0, 0.5), "critical_slip"),
    (lambda: from_characteristics(1.0, 0.2, 1.2), "mu_sliding"),
    (lambda: burckhardt_mu(0.1, "lava"), "surface"),
])
def test_bad_input_raises(call, name):
    with pytest.raises(ParameterError, match=f"'{name}'"):
        call()
