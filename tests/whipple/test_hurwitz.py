"""Routh-Hurwitz stability measures and the CasADi linear matrices.

Oracles: the numpy/C linearisation (``Whipple.linear_matrices``), numpy's
eigenvalues of the state matrix, and the eigenvalue route of
``bikemodels stability`` (``stability.analyse``, brentq-refined to ~1e-15).
"""
import numpy as np
import pytest

from bikemodels.casadi_functions import linear_matrices_function
from bikemodels.whipple import Whipple, hurwitz, stability

SPEEDS = np.linspace(0.0, 15.0, 1501)
# (rear crown, front crown) [m]; the benchmark wheels have rR = 0.3, rF = 0.35:
# rear crowns above 0.3 are barrel rollers.
REGULAR = [(0.0, 0.0), (0.01, 0.0), (0.05, 0.0), (0.3, 0.0), (0.0, 0.02), (0.05, 0.05),
           (0.1, 0.02), (0.3, 0.1), (0.5, 0.05), (1.0, 0.0), (2.0, 0.1), (2.0, 0.3)]
# no self-stable range at all: the front crown is too large
DEGENERATE = [(0.0, 0.05), (0.0, 0.1), (0.3, 0.3), (2.0, 0.6), (1.0, 0.6)]


@pytest.fixture(scope="module")
def casadi_matrices():
    return linear_matrices_function()


def matrices(rc):
    m = Whipple().with_crowns(*rc).linear_matrices()
    return m.M, m.C1, m.K0, m.K2, m.g


@pytest.mark.parametrize("rc", REGULAR + DEGENERATE[:2])
def test_casadi_matrices_equal_native(casadi_matrices, rc):
    bike = Whipple().with_crowns(*rc)
    native = bike.linear_matrices()
    out = casadi_matrices(p=bike.p)
    for key in ("M", "C1", "K0", "K2"):
        ref = getattr(native, key)
        # measured: <= 1.5e-14 absolute on entries up to ~80
        assert np.abs(np.array(out[key]) - ref).max() <= 1e-12 * max(1.0, np.abs(ref).max()), key


def test_coefficients_are_those_of_the_eigenvalues():
    """a_i / a4 are the elementary symmetric functions of numpy's eigenvalues."""
    M, C1, K0, K2, g = matrices((0.3, 0.1))
    P = hurwitz.polynomials(M, C1, K0, K2, g)
    for v in (0.0, 1.3, 4.7, 9.0):
        A = stability.state_matrix(M, C1, K0, K2, g, v)
        ref = np.poly(np.linalg.eigvals(A)).real[::-1]  # [a0/a4, ..., 1]
        a = np.array(hurwitz.coefficients(P, v), dtype=float) / P.a4
        assert np.allclose(a, ref, rtol=1e-11, atol=1e-11)


def test_shifted_polynomial_moves_the_roots():
    M, C1, K0, K2, g = matrices((0.05, 0.0))
    P = hurwitz.polynomials(M, C1, K0, K2, g)
    a = np.array(hurwitz.coefficients(P, 5.0), dtype=float)
    roots = np.roots(a[::-1])
    b = np.array(hurwitz.shifted(list(a), 0.7))
    assert np.allclose(np.sort_complex(np.roots(b[::-1])), np.sort_complex(roots + 0.7), atol=1e-9)


@pytest.mark.parametrize("rc", REGULAR)
def test_hurwitz_speeds_equal_eigenvalue_route(rc):
    args = matrices(rc)
    res = stability.analyse(*args, SPEEDS)
    weave, capsize = hurwitz.critical_speeds(*args, v_max=SPEEDS[-1])
    assert res.weave_speed is not None
    assert weave == pytest.approx(res.weave_speed, abs=1e-8)
    if res.capsize_speed is None:
        assert capsize is None
    else:
        assert capsize == pytest.approx(res.capsize_speed, abs=1e-8)
    # the smooth closed forms the optimiser uses give the same numbers
    P = hurwitz.polynomials(*args)
    assert np.sqrt(hurwitz.weave_speed_squared(P)) == pytest.approx(res.weave_speed, abs=1e-8)
    if capsize is not None:
        assert np.sqrt(hurwitz.capsize_speed_squared(P)) == pytest.approx(capsize, abs=1e-8)


@pytest.mark.parametrize("rc", REGULAR + DEGENERATE)
def test_stable_ranges_equal_eigenvalue_route(rc):
    args = matrices(rc)
    res = stability.analyse(*args, SPEEDS)
    ours = hurwitz.stable_ranges(*args, 0.0, SPEEDS[-1])
    assert len(ours) == len(res.stable_ranges)
    for (lo, hi), (lo2, hi2) in zip(ours, res.stable_ranges):
        assert lo == pytest.approx(lo2, abs=1e-8) and hi == pytest.approx(hi2, abs=1e-8)


def test_degenerate_cases_report_no_false_weave_speed():
    """Where the eigenvalue route finds no self-stable range, a Hurwitz weave
    speed, if any, must start a stable range (a real stabilisation)."""
    for rc in DEGENERATE:
        args = matrices(rc)
        weave, _ = hurwitz.critical_speeds(*args, v_max=15.0)
        ranges = hurwitz.stable_ranges(*args, 0.0, 15.0)
        if weave is not None:
            assert any(abs(lo - weave) < 1e-9 for lo, _ in ranges)


def test_casadi_closed_forms_and_gradients_match_native_differences(casadi_matrices):
    """d(weave speed)/d(rcR, rcF) and d(capsize speed)/d(...) by CasADi AD equal
    central differences of the eigenvalue route on the native matrices."""
    import casadi as ca

    base = Whipple().with_crowns(0.05, 0.01)
    names = list(base.parameters.to_dict())
    iR, iF = names.index("rcR"), names.index("rcF")
    x = ca.SX.sym("x", 2)
    p = ca.SX(base.p.reshape(-1, 1))
    p[iR], p[iF] = x[0], x[1]
    out = casadi_matrices(p=p)
    P = hurwitz.polynomials(out["M"], out["C1"], out["K0"], out["K2"], base.parameters.g)
    speeds = ca.vertcat(ca.sqrt(hurwitz.weave_speed_squared(P)),
                        ca.sqrt(hurwitz.capsize_speed_squared(P)))
    f = ca.Function("f", [x], [speeds, ca.jacobian(speeds, x)])
    val, jac = (np.array(a) for a in f([0.05, 0.01]))

    def eig_route(rcR, rcF):
        res = Whipple().with_crowns(rcR, rcF).stability(np.linspace(3.0, 7.0, 401))
        return np.array([res.weave_speed, res.capsize_speed])

    assert np.allclose(val.ravel(), eig_route(0.05, 0.01), atol=1e-8)
    h = 1e-5
    fd = np.column_stack([(eig_route(0.05 + h, 0.01) - eig_route(0.05 - h, 0.01)) / (2 * h),
                          (eig_route(0.05, 0.01 + h) - eig_route(0.05, 0.01 - h)) / (2 * h)])
    # central differences: truncation ~h^2 f''' and roundoff ~1e-15/h; measured ~1e-7
    assert np.allclose(jac, fd, rtol=1e-5, atol=1e-6)


def child_bike():
    from importlib import resources

    from bikemodels.whipple import load_parameters

    path = resources.files("bikemodels.whipple").joinpath("data/child_balance_bike_roller.toml")
    return load_parameters(str(path))


def test_child_roller_bike_is_shipped_and_a_roller():
    p = child_bike()
    assert p.rcR > p.rR  # the rear "wheel" is a barrel roller
    assert p.rcF > 0.0 and p.IRyy <= 2 * p.IRxx


@pytest.mark.parametrize("change", [{}, {"rcR": 0.05}, {"rcR": 1.0}, {"rR": 0.06}, {"IRyy": 0.001},
                                    {"mR": 3.0}, {"zB": -0.6}])
def test_hurwitz_equals_eigenvalue_route_on_the_roller_bike(change):
    m = Whipple(child_bike().replace(**change)).linear_matrices()
    args = (m.M, m.C1, m.K0, m.K2, m.g)
    res = stability.analyse(*args, np.linspace(0.0, 12.0, 1201))
    weave, capsize = hurwitz.critical_speeds(*args, v_max=12.0)
    assert weave == pytest.approx(res.weave_speed, abs=1e-8)
    assert (capsize is None and res.capsize_speed is None) or \
        capsize == pytest.approx(res.capsize_speed, abs=1e-8)
    ours = hurwitz.stable_ranges(*args, 0.0, 12.0)
    assert np.allclose(ours, res.stable_ranges, atol=1e-8, rtol=0)


def test_casadi_matrix_derivatives_match_native_central_differences(casadi_matrices):
    """d(M, C1, K0, K2)/d(rcR, rcF) by CasADi AD vs central differences of the C/numpy path."""
    import casadi as ca

    base = Whipple().with_crowns(0.3, 0.04)  # rcR = rR: the crown centre at the wheel centre
    names = list(base.parameters.to_dict())
    p = ca.SX.sym("p", len(names))
    out = casadi_matrices(p=p)
    flat = ca.vertcat(*[ca.vec(out[k]) for k in ("M", "C1", "K0", "K2")])
    idx = [names.index("rcR"), names.index("rcF")]
    jac = np.array(ca.Function("j", [p], [ca.jacobian(flat, p)])(base.p))[:, idx]

    def native(rcR, rcF):
        m = Whipple().with_crowns(rcR, rcF).linear_matrices()
        return np.concatenate([getattr(m, k).ravel(order="F") for k in ("M", "C1", "K0", "K2")])

    h = 1e-6
    fd = np.column_stack([(native(0.3 + h, 0.04) - native(0.3 - h, 0.04)) / (2 * h),
                          (native(0.3, 0.04 + h) - native(0.3, 0.04 - h)) / (2 * h)])
    # roundoff of the differences ~1e-14 * 80 / 1e-6 ~ 1e-6; measured below 2e-7
    assert np.abs(jac - fd).max() < 5e-6
    assert np.abs(jac).max() > 1.0  # the crowns do move the matrices
