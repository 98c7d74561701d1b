"""The generated CasADi functions equal the generated C (same programs, two back ends)."""
import numpy as np
import pytest

from bikemodels.casadi_functions import casadi_functions
from bikemodels.whipple import Whipple


@pytest.fixture(scope="module")
def setup():
    return Whipple().with_crowns(rear=0.11, front=0.23), casadi_functions("whipple_toroidal")


@pytest.mark.parametrize("name", ["eom", "constraints", "holonomic", "energy", "contact_points"])
def test_casadi_equals_c(setup, name):
    bike, funcs = setup
    rng = np.random.default_rng(7)
    q, u, r = rng.uniform(-0.5, 0.5, 9), rng.uniform(-2, 2, 9), rng.uniform(-1, 1, 3)
    args = {"q": q, "u": u, "r": r, "p": bike.p}
    f = funcs[name]
    ca_out = np.array(f(*[args[f.name_in(i)] for i in range(f.n_in())])).ravel()
    c_out = bike.native.evaluate(name, q, u, r, bike.p)
    assert np.abs(ca_out - c_out).max() <= 1e-13 * max(1.0, np.abs(c_out).max())


def test_casadi_linear_terms_and_exact_derivative(setup):
    """The linear program agrees with C, and CasADi's AD of the holonomic residual
    equals the generated gradient (two independent differentiations)."""
    import casadi as ca
    bike, funcs = setup
    lin = funcs["linear"]
    assert np.allclose(np.array(lin([4.0], bike.p)).ravel(),
                       bike.native.evaluate("linear", u=[4.0], p=bike.p), rtol=1e-13, atol=1e-12)
    q = ca.SX.sym("q", 9)
    hol = funcs["holonomic"]
    out = hol(q, bike.p)
    jac = ca.Function("holonomic_gradient", [q], [ca.jacobian(out[:2], q)])
    q0 = np.array([0, 0, 0, 0.1, 0.2, -0.05, 0, 0.3, 0])
    generated = bike.native.evaluate("holonomic", q0, None, None, bike.p)[2:].reshape(2, 9)
    assert np.allclose(np.array(jac(q0)), generated, rtol=1e-13, atol=1e-14)
