"""The compiled Whipple model against Basu-Mandal et al. (2007) Table 1.

Basu-Mandal, Chatterjee & Papadopoulos (2007), Proc. R. Soc. A 463:1983,
Table 1: one state of the benchmark bicycle (Meijaard 2007 parameters,
knife-edge wheels) and the nine accelerations it produces, to 13-14
significant digits, in their coordinates (see ``tests/oracles/basu_mandal.py``).
The state is completed (pitch, dependent speeds) by the compiled model's own
constraints, and its mapped-back dependent quantities must match the table
too. The symbolic derivation is checked against the same table in
tests/codegen/test_whipple_toroidal_basu_mandal.py.

Tolerance. The published state satisfies the constraints only to its
published digits, and the accelerations are sensitive to it: rounding the
inputs moves some outputs by several units in their last published digit.
So each comparison allows half a unit in the last published digit of the
compared number plus the (linearised, worst-case) effect of rounding each
published input we use by half a unit in its last digit. These bounds are
1e-13 to 3e-12 relative; a test asserts they stay below 1e-11, so a genuine
modelling error cannot hide in them.
"""
from __future__ import annotations

import numpy as np
import pytest

from bikemodels.whipple import Whipple, WhippleParameters
from tests.oracles import basu_mandal as bm


class CompiledWhipple:
    """The compiled model behind the interface BasuCase asks of a model."""

    def __init__(self):
        self.bike = Whipple(WhippleParameters.benchmark())
        self.native = self.bike.native
        self.coordinate_names = self.bike.coordinate_names
        self.n_u = len(self.bike.speed_names)
        self.ind_u = list(self.native.independent_speeds)
        self._names = list(WhippleParameters.benchmark().to_dict())

    def parameter_index(self, name):
        return self._names.index(name)

    def project_coordinates(self, q, p):
        return self.native.project(q, p, tol=1e-14)  # as tight as the reference model

    def dependent_speeds(self, q, u_independent, p):
        u = np.zeros(self.n_u)
        u[self.ind_u] = u_independent
        return self.native.dependent_speeds(q, u, p)

    def solve(self, q, u, p):
        return self.native.accelerations(q, u, p)


@pytest.fixture(scope="module")
def case():
    model = CompiledWhipple()
    return bm.BasuCase(model, model.bike.p)


def test_tolerances_are_tight(case):
    """The rounding allowances must not be able to hide a modelling error."""
    published = {**bm.TABLE1_INPUT, **bm.TABLE1_OUTPUT}
    loose = {n: t / abs(float(published[n])) for n, t in case.tolerances().items()
             if t > bm.MAX_RELATIVE_TOLERANCE * abs(float(published[n]))}
    assert not loose, f"relative tolerances above {bm.MAX_RELATIVE_TOLERANCE}: {loose}"


@pytest.mark.parametrize("name", bm.CHECKED_INPUTS)
def test_mapped_state_matches_table1(case, name):
    """The state completed by the compiled constraints, mapped back, is theirs."""
    bm.assert_matches(case, name, bm.TABLE1_INPUT)


def test_state_satisfies_the_compiled_constraints(case):
    native, q, u, p = case.model.native, case.q, case.u, case.p
    n_hol = native.manifest["sizes"]["n_hol"]
    assert np.max(np.abs(native.evaluate("holonomic", q=q, p=p)[:n_hol])) < 1e-14
    A = native.evaluate("constraints", q=q, p=p).reshape(-1, len(q))
    assert np.max(np.abs(A @ u)) < 1e-13
    assert q[case.model.coordinate_names.index("z")] == 0.0


def test_compiled_whipple_matches_table1(case):
    """``Whipple(params).accelerations(q, u)`` at Table 1's state: the nine
    published accelerations, in our coordinate order, mapped to theirs."""
    udot = np.asarray(case.model.bike.accelerations(case.q.copy(), case.u.copy()), dtype=float)
    assert udot.shape == (9,)
    basu = bm.basu_from_state(case.model, case.q, case.u, case.p, udot)
    tol = case.tolerances()
    failures = [bm.report(n, basu[n], bm.TABLE1_OUTPUT[n], tol[n]) for n in bm.ACCELERATIONS
                if not abs(basu[n] - float(bm.TABLE1_OUTPUT[n])) <= tol[n]]
    assert not failures, "\n".join(failures)
