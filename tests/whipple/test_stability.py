"""Stability analysis: characteristic speeds, stable ranges, mode labels.

Oracles: Meijaard et al. (2007) Table 2 and characteristic speeds; exact
facts of the model that do not go through our eigen solver: an eigenvalue
is 0 exactly where det(g K0 + v^2 K2) = 0 (so the capsize speeds are the
roots of a quadratic in v^2), the weave speed is a zero of the Hurwitz
determinant of the characteristic polynomial, and numpy's eigenvalues of
the state matrix on either side of every reported speed.
"""
import json

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import brentq

from bikemodels.whipple import stability
from bikemodels.errors import ParameterError

from tests.oracles import published

G = 9.81


@pytest.fixture(scope="module")
def bench():
    return tuple(published.matrix(n) for n in ("M", "C1", "K0", "K2"))


@pytest.fixture(scope="module")
def result(bench):
    return stability.analyse(*bench, G)


def max_real_numpy(model, v):
    """Largest real part from numpy on an independently built state matrix."""
    M, C1, K0, K2 = model
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ (G * K0 + v * v * K2), -v * Mi @ C1]])
    return np.linalg.eigvals(A).real.max()


def zero_eigenvalue_speeds(model, lo, hi):
    """Speeds in (lo, hi) where det(g K0 + v^2 K2) = 0: a root at s = 0.
    det is a quadratic in w = v^2: detK2 w^2 + g X w + g^2 detK0."""
    _, _, K0, K2 = model
    X = K0[0, 0] * K2[1, 1] + K2[0, 0] * K0[1, 1] - K0[0, 1] * K2[1, 0] - K2[0, 1] * K0[1, 0]
    w = np.roots([np.linalg.det(K2), G * X, G * G * np.linalg.det(K0)])
    w = np.real(w[np.isreal(w) & (np.real(w) > 0)])
    v = np.sort(np.sqrt(w))
    return v[(v > lo) & (v < hi)]


def hurwitz3(model, v):
    """Hurwitz determinant a1 a2 a3 - a0 a3^2 - a1^2 a4 of the monic
    characteristic polynomial (numpy's np.poly of the state matrix): zero
    where a complex pair crosses the imaginary axis."""
    M, C1, K0, K2 = model
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ (G * K0 + v * v * K2), -v * Mi @ C1]])
    a0, a1, a2, a3, a4 = np.poly(A)
    return a1 * a2 * a3 - a0 * a3 ** 2 - a1 ** 2 * a4


def assert_is_boundary(model, v, h=1e-7):
    """numpy agrees that stability changes at v."""
    left, right = max_real_numpy(model, v - h), max_real_numpy(model, v + h)
    assert (left < 0) != (right < 0), (v, left, right)


# -- benchmark: published numbers -----------------------------------------------

def test_weave_and_capsize_speeds_published(result):
    # the published matrices have 14-15 significant digits; their rounding
    # moves these speeds by at most ~7e-14 (weave) and ~1.7e-13 (capsize)
    assert abs(result.weave_speed - published.characteristic("weave_speed")) < 1e-12
    assert abs(result.capsize_speed - published.characteristic("capsize_speed")) < 1e-12


def test_double_root_published(result):
    assert abs(result.double_root_speed - published.characteristic("double_root_speed")) < 1e-12
    assert abs(result.double_root_value - published.characteristic("double_root_value")) < 1e-11


def test_weave_frequency_at_weave_speed(bench, result):
    ev = stability.eigenvalues(*bench, G, result.weave_speed)
    freq = ev[ev.imag > 0].imag
    assert freq.size == 1
    assert abs(freq[0] - published.characteristic("weave_frequency_at_weave_speed")) < 1e-11
    assert abs(ev[ev.imag > 0].real[0]) < 1e-12


def test_stable_range_is_between_weave_and_capsize(result):
    assert len(result.stable_ranges) == 1
    lo, hi = result.stable_ranges[0]
    assert abs(lo - published.characteristic("weave_speed")) < 1e-12
    assert abs(hi - published.characteristic("capsize_speed")) < 1e-12


def test_capsize_speed_is_where_det_K_vanishes(bench, result):
    (vc,) = zero_eigenvalue_speeds(bench, 0.0, 10.0)
    assert abs(result.capsize_speed - vc) < 1e-12


def test_crossings_are_exactly_weave_then_capsize(result):
    assert [(c.mode, c.direction) for c in result.crossings] == [
        ("weave", "stabilising"), ("capsize", "destabilising")]


def test_mode_labels_follow_meijaard(bench, result):
    """Table 2 lists weave (pair), capsize, caster for v >= 1; at v = 0 the
    weave is the two positive real roots that later merge (Meijaard 2007,
    section 6), capsize -3.13, caster -5.53."""
    table = published.table2_eigenvalues()
    df = result.to_dataframe().set_index("speed")
    for v in range(1, 11):
        row = df.loc[float(v)]
        weave, capsize, caster = table[float(v)][0], table[float(v)][2], table[float(v)][3]
        assert abs(complex(row.weave_1_real, row.weave_1_imag) - weave) < 1e-10 * abs(weave)
        assert abs(complex(row.weave_2_real, row.weave_2_imag) - np.conj(weave)) < 1e-10 * abs(weave)
        assert abs(row.capsize_real - capsize.real) < 1e-10 * abs(capsize) and row.capsize_imag == 0
        assert abs(row.caster_real - caster.real) < 1e-10 * abs(caster) and row.caster_imag == 0
    at0 = df.loc[0.0]
    assert at0.weave_1_real == pytest.approx(5.53094371765393, rel=1e-12)
    assert at0.weave_2_real == pytest.approx(3.13164324790656, rel=1e-12)
    assert at0.capsize_real == pytest.approx(-3.13164324790656, rel=1e-12)
    assert at0.caster_real == pytest.approx(-5.53094371765393, rel=1e-12)
    # weave labels stay on the pair that merges at v_d: its real part moves
    # by < 0.5 per 1 cm/s step (only the square-root branch point at v_d
    # makes it steep); a label jumping to another root would move it by > 6
    w = df.weave_1_real.to_numpy()
    assert np.abs(np.diff(w)).max() < 0.5


def meijaard_labels(model, v):
    """Labels from numpy's eigenvalues at one speed, by Meijaard's description
    (2007, section 6): the weave is the complex pair, or below its birth the
    two largest real roots; of the other (real) roots capsize is the larger,
    caster the smaller. Returns {label: [eigenvalues]}."""
    M, C1, K0, K2 = model
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ (G * K0 + v * v * K2), -v * Mi @ C1]])
    w = np.linalg.eigvals(A)
    pair = np.abs(w.imag) > 1e-9 * np.abs(w).max()
    real = sorted(w[~pair].real, reverse=True)
    weave, rest = (list(w[pair]), real) if pair.any() else (real[:2], real[2:])
    assert len(weave) == len(rest) == 2, w  # premise: at most one complex pair
    return {"weave": weave, "capsize": [rest[0]], "caster": [rest[1]]}


def test_labels_every_speed(bench, result):
    """Every root at every speed of the 0-10 m/s scan carries the label that
    Meijaard's description gives it (numpy's roots, ranked independently)."""
    for i, v in enumerate(result.speeds):
        assert sorted(result.modes[i]) == ["capsize", "caster", "weave", "weave"]
        scale = np.abs(result.eigenvalues[i]).max()
        for mode, roots in meijaard_labels(bench, v).items():
            ours = result.eigenvalues[i][result.modes[i] == mode]
            for z in roots:  # measured: 1e-14 of the largest root
                assert np.abs(ours - z).min() < 1e-9 * scale, (v, mode, ours, roots)


def test_negative_speeds_keep_forward_characteristic_speeds(bench):
    r = stability.analyse(*bench, G, np.linspace(-10, 10, 2001))
    assert abs(r.weave_speed - published.characteristic("weave_speed")) < 1e-12
    assert abs(r.capsize_speed - published.characteristic("capsize_speed")) < 1e-12
    assert abs(r.double_root_speed - published.characteristic("double_root_speed")) < 1e-12
    assert len(r.stable_ranges) == 1  # backwards riding is never self-stable
    # forward speeds labelled as in a forward-only scan (no continuity
    # through v = 0, where the roles of the roots swap: s(-v) = -s(v))
    fwd = stability.analyse(*bench, G, np.linspace(0, 10, 1001))
    np.testing.assert_array_equal(r.modes[1000:], fwd.modes)
    assert [(c.mode, c.direction) for c in r.crossings if c.speed > 0] == [
        ("weave", "stabilising"), ("capsize", "destabilising")]


def test_scan_below_weave_birth(bench):
    """0..0.5 m/s: no complex pair anywhere; the weave is still the two
    largest (positive) real roots, there are no critical speeds."""
    r = stability.analyse(*bench, G, np.linspace(0, 0.5, 51))
    assert (r.eigenvalues.imag == 0).all()
    assert all(list(m) == ["weave", "weave", "capsize", "caster"] for m in r.modes)
    assert (r.weave_speed, r.capsize_speed, r.double_root_speed) == (None, None, None)
    assert r.stable_ranges == [] and r.crossings == []


# -- other bicycles: what exists is reported, what does not is None -----------

@pytest.fixture(scope="module")
def no_capsize(bench):
    """K2[0, 1] raised: det(g K0 + v^2 K2) > 0 at every speed, so no root
    ever passes through 0 and the capsize mode cannot go unstable."""
    M, C1, K0, K2 = (m.copy() for m in bench)
    K2[0, 1] = 90.0
    return M, C1, K0, K2


def test_no_capsize_instability_reports_none(no_capsize):
    assert zero_eigenvalue_speeds(no_capsize, 0.0, 1e6).size == 0  # premise
    r = stability.analyse(*no_capsize, G, np.linspace(0, 20, 2001))
    assert r.capsize_speed is None
    assert all(c.mode != "capsize" for c in r.crossings)
    # stable from the weave speed to the end of the scan (open end)
    assert len(r.stable_ranges) == 1 and r.stable_ranges[0][1] == 20.0
    vw = r.weave_speed
    assert abs(r.stable_ranges[0][0] - vw) < 1e-12
    assert_is_boundary(no_capsize, vw)
    # independent: the Hurwitz determinant vanishes there
    ref = brentq(lambda v: hurwitz3(no_capsize, v), vw - 0.5, vw + 0.5, xtol=1e-15)
    assert abs(vw - ref) < 1e-9
    assert r.to_dict()["capsize_speed"] is None


@pytest.fixture(scope="module")
def two_ranges(bench):
    """K2[1, 0] = -0.01 makes det K2 > 0: det(g K0 + v^2 K2) has two
    positive zeros, capsize is unstable between them and stable again
    beyond: two self-stable ranges in 0..20 m/s."""
    M, C1, K0, K2 = (m.copy() for m in bench)
    K2[1, 0] = -0.01
    return M, C1, K0, K2


def test_two_stable_ranges(two_ranges):
    r = stability.analyse(*two_ranges, G, np.linspace(0, 20, 2001))
    assert len(r.stable_ranges) == 2
    (a, b), (c, d) = r.stable_ranges
    assert a < b < c < d == 20.0
    vc1, vc2 = zero_eigenvalue_speeds(two_ranges, 0.0, 20.0)
    assert abs(b - vc1) < 1e-10 and abs(c - vc2) < 1e-10
    assert abs(r.capsize_speed - vc1) < 1e-10
    caps = [(c_.speed, c_.direction) for c_ in r.crossings if c_.mode == "capsize"]
    assert len(caps) == 2 and caps[0][1] == "destabilising" and caps[1][1] == "stabilising"
    assert abs(caps[1][0] - vc2) < 1e-10
    for v in (a, b, c):
        assert_is_boundary(two_ranges, v)
    for v in (0.5 * (a + b), 0.5 * (c + d)):
        assert max_real_numpy(two_ranges, v) < 0
    assert max_real_numpy(two_ranges, 0.5 * (b + c)) > 0


def test_no_stable_range(bench):
    """Without the speed-dependent stiffness (K2 = 0) the weave never
    stabilises: no stable speed, no weave speed."""
    M, C1, K0, _ = bench
    model = (M, C1, K0, np.zeros((2, 2)))
    speeds = np.linspace(0, 20, 401)
    assert all(max_real_numpy(model, v) > 0 for v in speeds)  # premise, by numpy
    r = stability.analyse(*model, G, speeds)
    assert r.stable_ranges == [] and r.weave_speed is None and r.capsize_speed is None
    d = r.to_dict()
    assert d["stable_ranges"] == [] and d["weave_speed"] is None


def test_scan_starting_inside_the_stable_range(bench):
    """No weave crossing in 5..10 m/s: weave speed None, range starts at 5."""
    r = stability.analyse(*bench, G, np.linspace(5, 10, 501))
    assert r.weave_speed is None and r.double_root_speed is None
    assert r.stable_ranges[0][0] == 5.0
    assert abs(r.stable_ranges[0][1] - published.characteristic("capsize_speed")) < 1e-12


def test_coarse_grid_finds_the_same_speeds(bench):
    r = stability.analyse(*bench, G, np.linspace(0, 10, 11))
    assert abs(r.weave_speed - published.characteristic("weave_speed")) < 1e-12
    assert abs(r.capsize_speed - published.characteristic("capsize_speed")) < 1e-12
    assert abs(r.double_root_speed - published.characteristic("double_root_speed")) < 1e-12


# -- result object ----------------------------------------------------------------

def test_dataframe_columns(result):
    df = result.to_dataframe()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == [
        "speed", "weave_1_real", "weave_1_imag", "weave_2_real", "weave_2_imag",
        "capsize_real", "capsize_imag", "caster_real", "caster_imag", "stable"]
    assert len(df) == len(result.speeds)
    inside = (df.speed > published.characteristic("weave_speed")) & (
        df.speed < published.characteristic("capsize_speed"))
    assert (df.stable == inside).all()


def test_to_dict_is_json_ready(result):
    d = result.to_dict()
    back = json.loads(json.dumps(d))
    assert back == d
    assert set(d) >= {"weave_speed", "capsize_speed", "stable_ranges", "speeds",
                      "eigenvalues", "modes", "double_root_speed", "crossings"}
    assert len(d["eigenvalues"]) == len(d["speeds"]) and len(d["eigenvalues"][0]) == 4
    assert all(len(z) == 2 for z in d["eigenvalues"][0])
    i5 = d["speeds"].index(5.0)
    assert d["eigenvalues"][i5][0] == pytest.approx([-0.32286642900409, 0.0], abs=1e-12)
    assert type(d["weave_speed"]) is float


def test_eigenvalues_vectors_through_stability(bench):
    ev, vec = stability.eigenvalues(*bench, G, [1.0, 2.0], vectors=True)
    assert ev.shape == (2, 4) and vec.shape == (2, 4, 4)
    A = stability.state_matrix(*bench, G, 2.0)
    np.testing.assert_allclose(A @ vec[1], vec[1] * ev[1], atol=1e-12)


def test_label_modes_standalone(bench):
    speeds = np.linspace(0, 10, 101)
    ev = stability.eigenvalues(*bench, G, speeds)
    labels = stability.label_modes(ev, speeds)
    assert labels.shape == (101, 4)
    assert list(labels[0]) == ["weave", "weave", "capsize", "caster"]
    assert list(labels[-1]) == ["capsize", "weave", "weave", "caster"]


# -- bad input --------------------------------------------------------------------

def test_bad_grid(bench):
    with pytest.raises(ParameterError, match="'speeds'.*increasing"):
        stability.analyse(*bench, G, [0.0, 2.0, 1.0])
    with pytest.raises(ParameterError, match="'speeds'.*at least one"):
        stability.analyse(*bench, G, [])
    with pytest.raises(ParameterError, match="'speeds'.*100 m/s"):
        stability.analyse(*bench, G, [0.0, 1e150])
    with pytest.raises(ParameterError, match="'speeds'.*at most 100000"):
        stability.analyse(*bench, G, np.linspace(0, 10, 100_001))
    with pytest.raises(ParameterError, match="'scan_range'.*contain"):
        stability.analyse(*bench, G, [1.0, 2.0], scan_range=(1.5, 3.0))
    with pytest.raises(ParameterError, match="'speeds'.*NaN"):
        stability.analyse(*bench, G, [0.0, np.nan])


def test_bad_model_names_argument(bench):
    M, C1, K0, K2 = bench
    with pytest.raises(ParameterError, match="'K0'"):
        stability.analyse(M, C1, K0 * np.nan, K2, G)
    with pytest.raises(ParameterError, match="'M'.*positive definite"):
        stability.analyse(-M, C1, K0, K2, G)
    with pytest.raises(ParameterError, match="'C1'.*shape"):
        stability.analyse(M, C1[:1], K0, K2, G)
    with pytest.raises(ParameterError, match="'g'"):
        stability.analyse(M, C1, K0, K2, np.inf)
