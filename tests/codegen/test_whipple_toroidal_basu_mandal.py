"""The symbolic derivation (codegen/whipple_toroidal.py) against Basu-Mandal
et al. (2007) Table 1, through the slow pure-Python reference model
(tests/oracles/reference_model.py: the same sympy expressions, no generated
code). Re-derives the model in sympy: marked slow, run once in CI
(`make test-slow`). The compiled model meets the same table in
tests/whipple/test_model_basu_mandal.py; the tolerances are explained there.
"""
from __future__ import annotations

import numpy as np
import pytest

from tests.oracles import basu_mandal as bm
from tests.oracles.reference_model import ReferenceModel, benchmark_parameters, get_spec

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def case():
    spec = get_spec()
    return bm.BasuCase(ReferenceModel(spec), benchmark_parameters(spec))


@pytest.mark.parametrize("name", bm.CHECKED_INPUTS)
def test_mapped_state_matches_table1(case, name):
    bm.assert_matches(case, name, bm.TABLE1_INPUT)


def test_state_satisfies_the_reference_constraints(case):
    m, q, u, p = case.model, case.q, case.u, case.p
    assert np.max(np.abs(m.holonomic(q, p))) < 1e-14
    assert np.max(np.abs(m.constraint_residual(q, u, p))) < 1e-13
    assert q[m.coordinate_names.index("z")] == 0.0


@pytest.mark.parametrize("name", bm.ACCELERATIONS)
def test_reference_accelerations_match_table1(case, name):
    """Reference-model accelerations at Table 1's state, to the published digits."""
    bm.assert_matches(case, name, bm.TABLE1_OUTPUT)


def test_reference_solution_is_consistent(case):
    """The KKT solution satisfies the acceleration-level constraints, and
    (dA/dt) u agrees with a finite difference of A(q) along q' = u; the
    motion conserves energy (no dissipation; ideal rolling does no work)."""
    m, q, u, p, udot = case.model, case.q, case.u, case.p, case.udot
    A = m.constraint_matrix(q, p)
    assert np.max(np.abs(A @ udot + m.adot_u(q, u, p))) < 1e-10
    h = 1e-5
    fd = (m.constraint_matrix(q + h * u, p) - m.constraint_matrix(q - h * u, p)) @ u / (2 * h)
    np.testing.assert_allclose(m.adot_u(q, u, p), fd, rtol=0, atol=1e-8)
    e_plus = m.energy(q + h * u, u + h * udot, p)
    e_minus = m.energy(q - h * u, u - h * udot, p)
    power = (e_plus - e_minus) / (2 * h)
    kinetic_scale = m.energy(q, u, p) - m.energy(q, np.zeros_like(u), p)
    assert abs(power) < 1e-7 * kinetic_scale
