"""The Whipple model against Basu-Mandal et al. (2007) Table 1.

Basu-Mandal, Chatterjee & Papadopoulos (2007), Proc. R. Soc. A 463:1983,
Table 1: one state of the benchmark bicycle (Meijaard 2007 parameters,
knife-edge wheels) and the nine accelerations it produces, to 13-14
significant digits, in their coordinates (see ``basu_mandal.py``).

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

from tests.oracles import basu_mandal as bm
from tests.oracles.reference_model import ReferenceModel, benchmark_parameters, get_spec

# Published inputs that are mapped: x, y, theta, betar, betaf (all exactly 0
# by the authors' choice, so not rounded) and these, rounded to the digits
# published. The others are checked as consequences (z, phi from our pitch;
# xd, yd, zd, thetad, phid, betafd from our dependent speeds); the mapped
# inputs themselves are not, since mapping them back is an exact inverse.
ROUNDED_INPUTS = ["psi", "psif", "psid", "betard", "psifd"]
CHECKED_INPUTS = ["z", "phi", "xd", "yd", "zd", "thetad", "phid", "betafd"]
MAX_RELATIVE_TOLERANCE = 1e-11


class BasuCase:
    """Reference model, benchmark parameters, our state at Table 1."""

    def __init__(self):
        self.spec = get_spec()
        self.model = ReferenceModel(self.spec)
        self.p = benchmark_parameters(self.spec)  # knife edge: rcR = rcF = 0
        self.q, self.u = bm.state_from_basu(self.model, self.p)
        self.udot, self.lam = self.model.solve(self.q, self.u, self.p)
        self.basu = bm.basu_from_state(self.model, self.q, self.u, self.p, self.udot)
        self._tol = None

    def evaluate(self, basu_inputs):
        q, u = bm.state_from_basu(self.model, self.p, basu_inputs)
        udot, _ = self.model.solve(q, u, self.p)
        return bm.basu_from_state(self.model, q, u, self.p, udot)

    def tolerances(self):
        """Per published quantity: 0.5 ulp + propagated input rounding."""
        if self._tol is None:
            names = bm.ACCELERATIONS + CHECKED_INPUTS
            published = {**bm.TABLE1_INPUT, **bm.TABLE1_OUTPUT}
            tol = {n: 0.5 * bm.last_digit_unit(published[n])
                   + 8 * np.finfo(float).eps * abs(float(published[n])) for n in names}
            base = {k: float(v) for k, v in bm.TABLE1_INPUT.items()}
            for name in ROUNDED_INPUTS:
                step = 1e-6 * max(1.0, abs(base[name]))
                plus, minus = dict(base), dict(base)
                plus[name] += step
                minus[name] -= step
                hi, lo = self.evaluate(plus), self.evaluate(minus)
                half_ulp = 0.5 * bm.last_digit_unit(bm.TABLE1_INPUT[name])
                for n in names:
                    tol[n] += abs((hi[n] - lo[n]) / (2 * step)) * half_ulp
            self._tol = tol
        return self._tol


@pytest.fixture(scope="module")
def case():
    return BasuCase()


def _report(name, computed, published, tol):
    return (f"{name}: computed {computed!r}, published {published}, "
            f"difference {computed - float(published):.3e} > tolerance {tol:.3e} "
            f"({bm.agreeing_digits(computed, published):.2f} digits agree)")


def test_tolerances_are_tight(case):
    """The rounding allowances must not be able to hide a modelling error."""
    published = {**bm.TABLE1_INPUT, **bm.TABLE1_OUTPUT}
    loose = {n: t / abs(float(published[n])) for n, t in case.tolerances().items()
             if t > MAX_RELATIVE_TOLERANCE * abs(float(published[n]))}
    assert not loose, f"relative tolerances above {MAX_RELATIVE_TOLERANCE}: {loose}"


@pytest.mark.parametrize("name", CHECKED_INPUTS)
def test_mapped_state_matches_table1(case, name):
    """Our completed state, mapped back, reproduces their published state.

    z and phi come from our holonomic constraint (pitch), xd, yd, zd,
    thetad, phid and betafd from our dependent speeds: a check of the
    coordinate mapping (signs, offsets, rear wheel centre vs contact,
    wheel angles relative to the frames).
    """
    computed = case.basu[name]
    published = bm.TABLE1_INPUT[name]
    tol = case.tolerances()[name]
    assert abs(computed - float(published)) <= tol, _report(name, computed, published, tol)


def test_state_satisfies_our_constraints(case):
    m, q, u, p = case.model, case.q, case.u, case.p
    assert np.max(np.abs(m.holonomic(q, p))) < 1e-14
    assert np.max(np.abs(m.constraint_residual(q, u, p))) < 1e-13
    assert q[m.coordinate_names.index("z")] == 0.0


@pytest.mark.parametrize("name", bm.ACCELERATIONS)
def test_reference_accelerations_match_table1(case, name):
    """Reference-model accelerations at Table 1's state, to the published digits."""
    computed = case.basu[name]
    published = bm.TABLE1_OUTPUT[name]
    tol = case.tolerances()[name]
    assert abs(computed - float(published)) <= tol, _report(name, computed, published, tol)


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


def test_compiled_whipple_matches_table1(case):
    """The native model (bikemodels.whipple.Whipple) at Table 1's state.

    ``Whipple(params).accelerations(q, u)`` returns udot, shape (9,), in our
    coordinate order, for the benchmark (knife-edge) parameters.
    """
    from bikemodels.whipple.parameters import WhippleParameters
    from bikemodels.whipple import Whipple

    params = WhippleParameters.benchmark()
    udot = np.asarray(Whipple(params).accelerations(case.q.copy(), case.u.copy()), dtype=float)
    assert udot.shape == (9,)
    basu = bm.basu_from_state(case.model, case.q, case.u, case.p, udot)
    tol = case.tolerances()
    failures = [_report(n, basu[n], bm.TABLE1_OUTPUT[n], tol[n]) for n in bm.ACCELERATIONS
                if not abs(basu[n] - float(bm.TABLE1_OUTPUT[n])) <= tol[n]]
    assert not failures, "\n".join(failures)
