"""The generated C equals a slow pure-Python evaluation of the same sympy
expressions. Re-derives the model in sympy: marked slow, run once in CI
(`make test-slow`)."""
import numpy as np
import pytest

from bikemodels.whipple import Whipple

from tests.oracles.reference_model import ReferenceModel, get_spec

pytestmark = pytest.mark.slow
RNG = np.random.default_rng(20070101)


@pytest.fixture(scope="module")
def models():
    bike = Whipple().with_crowns(rear=0.07, front=0.31)
    return bike, ReferenceModel(get_spec())


def _random_state(bike, rng):
    q = rng.uniform(-0.6, 0.6, 9)
    q[[0, 1]] = rng.uniform(-5, 5, 2)
    u = rng.uniform(-3, 3, 9)
    r = rng.uniform(-2, 2, 3)
    return q, u, r


def _rel(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)


@pytest.mark.parametrize("seed", range(5))
def test_terms_match_reference(models, seed):
    bike, ref = models
    rng = np.random.default_rng(seed)
    q, u, r = _random_state(bike, rng)
    p = bike.p
    eom = bike.native.evaluate("eom", q, u, r, p)
    n = 9
    assert _rel(eom[:n * n].reshape(n, n), ref.mass_matrix(q, p)) < 1e-12
    assert _rel(eom[n * n:n * n + n], ref.forcing(q, u, p, r)) < 1e-12
    assert _rel(eom[n * n + n:], ref.adot_u(q, u, p)) < 1e-12
    A = bike.native.evaluate("constraints", q, None, None, p).reshape(6, n)
    assert _rel(A, ref.constraint_matrix(q, p)) < 1e-12
    hol = bike.native.evaluate("holonomic", q, None, None, p)
    assert _rel(hol[:2], ref.holonomic(q, p)) < 1e-12
    # The Newton projection's gradient: the holonomic rows of A are dh/dq.
    assert _rel(hol[2:].reshape(2, n), ref.constraint_matrix(q, p)[:2]) < 1e-12
    assert _rel(bike.native.evaluate("energy", q, u, None, p), np.atleast_1d(ref.energy(q, u, p))) < 1e-12


@pytest.mark.parametrize("seed", range(3))
def test_accelerations_match_reference(models, seed):
    bike, ref = models
    rng = np.random.default_rng(100 + seed)
    q, u, r = _random_state(bike, rng)
    q = bike.native.project(q, bike.p)
    u = bike.native.dependent_speeds(q, u, bike.p)
    udot, lam = bike.native.accelerations(q, u, bike.p, r)
    ref_udot, ref_lam = ref.solve(q, u, bike.p, r)
    assert _rel(udot, ref_udot) < 1e-10
    assert _rel(lam, ref_lam) < 1e-10
