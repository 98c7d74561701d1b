"""The shipped 47-622 trekking tyre: the paper's numbers, its grips, and that
its documented derivation still produces it."""
import numpy as np
import pytest

from bikemodels.tyre import (BICYCLE_TYRE_PATH, GRIPS, MagicFormula, derive_bicycle_tyre,
                             grip_scaling, load_bicycle_tyre)


@pytest.fixture(scope="module")
def props():
    return load_bicycle_tyre()


def test_paper_values(props):
    # Maier et al. 2017, Table 2
    assert props.unloaded_radius == 0.353
    assert props.vertical_stiffness == 200e3
    assert props.vertical_damping == 1e3
    assert props.version == "5.2" and props.fittyp == 6


def test_documented_in_a_comment_block(props):
    text = "\n".join(props.header)
    for words in ("47-622", "10.1007/s11044-017-9576-5", "Burckhardt", "ASSUMPTION",
                  "FNOMIN", "PTX1"):
        assert words in text
    assert all(line.startswith("!") for line in props.header)


def test_relaxation_length_from_the_assumed_carcass_stiffness(props):
    tyre = MagicFormula(props)
    # sigma = Kxk / Cx with Cx = 200 kN/m
    for fz in (200.0, 500.0, 1000.0):
        assert tyre.relaxation_length(fz) == pytest.approx(
            tyre.slip_stiffness(fz) / 200e3, rel=1e-5)


@pytest.mark.parametrize("grip", sorted(GRIPS))
def test_each_grip_follows_its_burckhardt_curve(props, grip):
    tyre = MagicFormula(props)
    factors = grip_scaling(tyre, grip)
    stored = {k: props.number(f"{grip.upper()}_{k}", section="BIKEMODELS_GRIPS")
              for k in factors}
    assert factors == stored  # read from the file, not refitted
    scaled = tyre.with_scaling(**factors)
    curve = GRIPS[grip].curve
    s = np.linspace(0.0, 1.0, 501)
    for fz in (150.0, 400.0, 1200.0):
        error = (scaled.fx0(-s, fz) / fz + curve.mu(s)) / curve.peak_mu
        assert np.sqrt(np.mean(error ** 2)) < 0.02
        assert np.max(np.abs(error)) < 0.06
    if grip == "good":
        assert factors == pytest.approx({k: 1.0 for k in factors}, abs=1e-4)


def test_derivation_reproduces_the_shipped_file(props):
    fresh = derive_bicycle_tyre()
    assert [s.name for s in fresh.sections] == [s.name for s in props.sections]
    for a, b in zip(fresh.sections, props.sections):
        assert set(a.entries) == set(b.entries), a.name
        for key in a.entries:
            x, y = a.entries[key].value, b.entries[key].value
            if isinstance(x, float):
                assert x == pytest.approx(y, rel=1e-4, abs=1e-5), key
            else:
                assert x == y, key
    assert BICYCLE_TYRE_PATH.name == "bicycle_47-622.tir"
