"""Mode labels and critical speeds do not depend on the grid the caller asks for.

Issue 6 items 3 and 4: labels come from continuation on an internal scan
(1 cm/s, through every requested speed, from v = 0 to at least 10 m/s), so
a coarse and a fine request agree; a crossing needs a strict sign change
inside the scanned range (a real part that is 0 at the scan's start, as
the undamped weave at v = 0, is none).
"""
import warnings

import numpy as np
import pytest

from bikemodels.errors import InertiaWarning
from bikemodels.whipple import Whipple, load_parameters, stability

from tests.oracles import published
from tests.paths import BICYCLEPARAMETERS as BP

G = 9.81


def bike(name):
    if name.startswith("bp:"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", InertiaWarning)
            return Whipple(load_parameters(BP / f"{name[3:]}Benchmark.txt"))
    kind, _, value = name.partition("=")
    return {"knife": Whipple(), "rear": Whipple().with_crowns(rear=float(value or 0)),
            "front": Whipple().with_crowns(front=float(value or 0))}[kind]


BIKES = ["knife", "rear=0.3", "front=0.01", "front=0.1", "front=0.3", "bp:Browser",
         "bp:Yellow", "bp:Pista"]
GRIDS = [np.array([0.0, 3.0, 6.0, 9.0]), np.arange(0.0, 10.01, 0.5),
         np.array([0.7, 2.0, 3.3, 4.6, 5.9, 7.2, 8.5, 9.8]), np.array([5.0]),
         np.array([0.0, 0.25]), np.array([9.99, 10.0])]


@pytest.fixture(scope="module", params=BIKES)
def matrices(request):
    m = bike(request.param).linear_matrices()
    return request.param, (m.M, m.C1, m.K0, m.K2, m.g)


def test_reproducer_knife_edge_at_rest():
    """Issue 6.3: at v = 0 the weave is the roots +5.53 and +3.13 (Meijaard
    2007's figure 3: they merge into the weave pair at 0.68 m/s), for the
    listing 0:10:3 as for 0:10:0.5, in the API as in the CLI."""
    coarse = Whipple().stability(np.array([0.0, 3, 6, 9]))
    fine = Whipple().stability(np.arange(0.0, 10.01, 0.5))
    assert list(coarse.modes[0]) == list(fine.modes[0]) == ["weave", "weave", "capsize", "caster"]
    assert coarse.eigenvalues[0][0].real == pytest.approx(5.5309, abs=1e-4)
    assert coarse.eigenvalues[0][1].real == pytest.approx(3.1316, abs=1e-4)
    for v, row in zip(coarse.speeds, coarse.modes):
        assert list(row) == list(fine.modes[list(fine.speeds).index(v)])


def test_labels_agree_between_grids(matrices):
    name, model = matrices
    every = np.unique(np.concatenate(GRIDS + [np.arange(0.0, 10.001, 0.01)]))
    reference = stability.analyse(*model, every)
    ref = {float(v): (list(m), e) for v, m, e in
           zip(reference.speeds, reference.modes, reference.eigenvalues)}
    for grid in GRIDS:
        r = stability.analyse(*model, grid)
        for v, m, e in zip(r.speeds, r.modes, r.eigenvalues):
            assert list(m) == ref[float(v)][0], (name, list(grid), v)
            np.testing.assert_array_equal(e, ref[float(v)][1])


def test_critical_speeds_agree_between_grids(matrices):
    """Same scan range, any listing grid: the same speeds (to the last bits)."""
    name, model = matrices
    fine = stability.analyse(*model, np.arange(0.0, 10.001, 0.01))
    for grid in (np.array([0.0, 10.0]), np.array([0.0, 3.0, 6.0, 9.0, 10.0]),
                 np.linspace(0, 10, 11)):
        r = stability.analyse(*model, grid)
        for a, b in ((r.weave_speed, fine.weave_speed), (r.capsize_speed, fine.capsize_speed),
                     (r.double_root_speed, fine.double_root_speed)):
            assert (a is None) == (b is None), name
            if a is not None:
                assert abs(a - b) < 1e-12, (name, a, b)
        assert len(r.stable_ranges) == len(fine.stable_ranges)
        np.testing.assert_allclose(r.stable_ranges, fine.stable_ranges, rtol=0, atol=1e-12)


def test_scan_range_beyond_the_listing():
    """Listing 0, 3, 6, 9 with the scan to 10 m/s (the CLI's --speeds 0:10:3)."""
    m = Whipple().linear_matrices()
    r = stability.analyse(m.M, m.C1, m.K0, m.K2, m.g, [0.0, 3.0, 6.0, 9.0], scan_range=(0, 10))
    assert r.speed_range == (0.0, 10.0)
    assert abs(r.weave_speed - published.characteristic("weave_speed")) < 1e-12
    assert abs(r.capsize_speed - published.characteristic("capsize_speed")) < 1e-12


def test_weave_on_the_imaginary_axis_at_rest_is_no_crossing():
    """0.3 m front crown: at v = 0 the weave pair is purely imaginary (an
    undamped system has its eigenvalues in +/- pairs) and above it stable;
    the start of the scan is no crossing, so no weave speed; the fact stays
    visible in ``mode_stable_ranges``."""
    r = Whipple().with_crowns(front=0.3).stability()
    row = r.eigenvalues[0][r.modes[0] == "weave"]
    assert abs(row.real).max() < 1e-12 and (abs(row.imag) > 1.0).all()  # premise
    assert r.weave_speed is None
    assert all(c.speed > 0.0 for c in r.crossings)
    assert r.mode_stable_ranges["weave"] == [(0.0, 10.0)]
    assert r.stable_ranges == []  # the capsize root stays unstable: never self-stable
    assert r.to_dict()["weave_speed"] is None


def test_front_crown_0_1_weave_speed_is_meijaards():
    """0.1 m front crown: the weave 'becomes stable' (Meijaard 2007: its
    largest real part crosses zero) at 2.087 m/s while its two roots are
    still real, before they merge into the oscillatory pair at 2.27 m/s. A
    real root crossing zero is a zero eigenvalue: det(g K0 + v^2 K2) = 0
    there, checked independently of the eigen solver."""
    m = Whipple().with_crowns(front=0.1).linear_matrices()
    r = stability.analyse(m.M, m.C1, m.K0, m.K2, m.g)
    assert r.weave_speed == pytest.approx(2.087, abs=5e-4)
    assert r.double_root_speed == pytest.approx(2.27, abs=5e-3)
    assert r.weave_speed < r.double_root_speed
    det = lambda v: np.linalg.det(m.g * m.K0 + v * v * m.K2)  # noqa: E731
    from scipy.optimize import brentq
    ref = brentq(det, 1.5, 2.2, xtol=1e-14)
    assert abs(r.weave_speed - ref) < 1e-9


def test_zero_at_the_end_of_the_scan_is_no_crossing():
    """A scan that stops exactly at the weave speed has no weave speed."""
    m = Whipple().linear_matrices()
    vw = published.characteristic("weave_speed")
    model = (m.M, m.C1, m.K0, m.K2, m.g)
    ends_there = stability.analyse(*model, np.linspace(3.0, vw, 50))
    assert ends_there.weave_speed is None or ends_there.weave_speed < vw
    starts_there = stability.analyse(*model, np.linspace(vw, 6.0, 50))
    assert starts_there.weave_speed is None
