"""Native eigenvalues of the linearised bicycle (bikemodels._native.eigen).

Oracles: Meijaard et al. (2007) Table 2 from the published section-5
matrices, numpy's LAPACK eigensolver on the 4x4 state matrix (built here,
independently of the module under test), and polynomials with known roots.
"""
import json
import threading

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from bikemodels._native import eigen
from bikemodels.errors import ParameterError

from tests.oracles import published
from tests.oracles.gil_probe import holds_the_gil, longest_stall

G = 9.81


@pytest.fixture(scope="module")
def bench():
    return tuple(published.matrix(n) for n in ("M", "C1", "K0", "K2"))


def state_matrix(M, C1, K0, K2, g, v):
    """x = [phi, delta, phidot, deltadot]; written out here, not imported."""
    Mi = np.linalg.inv(M)
    return np.block([[np.zeros((2, 2)), np.eye(2)],
                     [-Mi @ (g * K0 + v * v * K2), -v * Mi @ C1]])


def match(ours, ref):
    """Reorder ref to pair each of ours with its nearest (optimal assignment)."""
    cost = np.abs(ours[:, None] - ref[None, :])
    rows, cols = linear_sum_assignment(cost)
    return ref[cols[np.argsort(rows)]]


def random_model(rng):
    """Well-conditioned random M (SPD), C1, K0, K2 of bicycle-like size."""
    A = rng.normal(size=(2, 2))
    M = A @ A.T + 0.5 * np.eye(2)
    return M, rng.normal(size=(2, 2)) * 3, rng.normal(size=(2, 2)) * 5, rng.normal(size=(2, 2)) * 2


# -- published numbers -----------------------------------------------------------

def test_table2_eigenvalues_to_1e10(bench):
    table = published.table2_eigenvalues()
    speeds = np.array(sorted(table))
    assert speeds.tolist() == list(range(11))
    ev = eigen.eigenvalues(*bench, G, speeds)
    assert ev.shape == (11, 4) and ev.dtype == np.complex128
    for i, v in enumerate(speeds):
        ref = match(ev[i], table[v])
        np.testing.assert_array_less(np.abs(ev[i] - ref), 1e-10 * np.abs(ref))


def test_table2_order_is_documented_sort(bench):
    """Real part descending, then imaginary descending: Table 2's own
    order (weave pair +imag first, capsize, caster) for v >= 1."""
    table = published.table2_eigenvalues()
    for v in range(1, 11):
        ev = eigen.eigenvalues(*bench, G, float(v))
        ref = table[float(v)]
        if v >= 5:  # there capsize lies above the weave real part
            ref = ref[[2, 0, 1, 3]]
        np.testing.assert_allclose(ev, ref, rtol=1e-10)


def test_speed_zero_pairs_are_sqrt_of_gravity_eigenvalues(bench):
    """v = 0: M s^2 + g K0 = 0, so s = +-sqrt(eig(-M^-1 g K0))."""
    M, C1, K0, K2 = bench
    lam = np.linalg.eigvals(-np.linalg.solve(M, G * K0))
    ref = np.sort(np.concatenate([np.sqrt(lam.astype(complex)), -np.sqrt(lam.astype(complex))]))[::-1]
    ev = eigen.eigenvalues(*bench, G, 0.0)
    np.testing.assert_allclose(ev, ref, rtol=1e-13)
    np.testing.assert_array_equal(ev.imag, 0.0)
    np.testing.assert_allclose(ev, -ev[::-1], rtol=1e-13)  # +- pairs


def test_speed_zero_oscillatory_pairs():
    """A stable upright (K0 positive definite) gives +-i omega pairs."""
    M = np.array([[2.0, 0.3], [0.3, 1.0]])
    K0 = np.array([[3.0, 0.5], [0.5, 2.0]])
    lam = np.linalg.eigvals(np.linalg.solve(M, G * K0))
    ev = eigen.eigenvalues(M, np.eye(2), K0, np.eye(2), G, 0.0)
    np.testing.assert_allclose(np.sort(ev.imag[ev.imag > 0]), np.sort(np.sqrt(lam)), rtol=1e-13)
    np.testing.assert_allclose(ev.real, 0.0, atol=1e-13)


def test_double_root_at_published_speed(bench):
    """At v_d the weave pair is a real double root (value published); just
    below it is two real roots, just above a complex pair."""
    vd = published.characteristic("double_root_speed")
    value = published.characteristic("double_root_value")
    ev = eigen.eigenvalues(*bench, G, np.array([vd - 1e-6, vd, vd + 1e-6]))
    below, at, above = ev
    # the pair mean is well conditioned; each root is only to ~sqrt(eps)
    for row in ev:
        assert abs(0.5 * (row[0] + row[1]) - value) < 1e-6
    assert abs(0.5 * (at[0] + at[1]).real - value) < 1e-12
    assert np.all(np.abs(at[:2] - value) < 1e-6)
    assert below[0].imag == below[1].imag == 0.0 and below[0].real > below[1].real
    assert above[0].imag > 0.0 and above[1] == np.conj(above[0])
    # the other two roots are simple and accurate: compare with numpy
    ref = match(at, np.linalg.eigvals(state_matrix(*bench, G, vd)))
    np.testing.assert_allclose(at[2:], ref[2:], rtol=1e-12)


def test_time_reversal(bench):
    """Riding backwards negates every eigenvalue: s(-v) = -s(v)."""
    v = np.linspace(0.1, 10.0, 50)
    fwd = eigen.eigenvalues(*bench, G, v)
    back = eigen.eigenvalues(*bench, G, -v)
    for a, b in zip(fwd, back):
        np.testing.assert_allclose(np.sort_complex(-a), np.sort_complex(b), rtol=1e-12, atol=1e-13)


# -- against numpy ---------------------------------------------------------------

@pytest.mark.parametrize("seed", range(6))
def test_matches_numpy_eig_on_random_models(seed):
    rng = np.random.default_rng(seed)
    model = random_model(rng)
    speeds = np.linspace(-10.0, 10.0, 201)
    ev = eigen.eigenvalues(*model, G, speeds)
    compared = 0
    for i, v in enumerate(speeds):
        ref = np.linalg.eigvals(state_matrix(*model, G, v))
        scale = np.abs(ref).max()
        gaps = np.abs(ref[:, None] - ref[None, :]) + np.eye(4) * scale
        if gaps.min() < 1e-3 * scale:  # near a multiple root neither is 1e-10 accurate
            continue
        compared += 1
        ref = match(ev[i], ref)
        np.testing.assert_array_less(np.abs(ev[i] - ref), 1e-10 * np.maximum(np.abs(ref), 1e-3 * scale))
    assert compared > 150


def test_sort_order_and_exact_conjugates():
    rng = np.random.default_rng(42)
    model = random_model(rng)
    ev = eigen.eigenvalues(*model, G, np.linspace(-20, 20, 801))
    key_ok = (ev.real[:, :-1] > ev.real[:, 1:]) | (
        (ev.real[:, :-1] == ev.real[:, 1:]) & (ev.imag[:, :-1] >= ev.imag[:, 1:]))
    assert key_ok.all()
    for row in ev:
        for z in row[row.imag > 0]:
            assert np.conj(z) in row  # exactly, not approximately
    # the complex roots come in pairs, so the count of real roots is even
    assert ((ev.imag == 0).sum(axis=1) % 2 == 0).all()


def test_charpoly_matches_state_matrix(bench):
    speeds = np.linspace(0.0, 10.0, 11)
    co = eigen.charpoly(*bench, G, speeds)
    for c, v in zip(co, speeds):
        ref = np.poly(state_matrix(*bench, G, v))
        np.testing.assert_allclose(c / c[0], ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


# -- eigenvectors ----------------------------------------------------------------

@pytest.mark.parametrize("which", ["benchmark", "random"])
def test_eigenvectors_solve_the_equations(bench, which):
    model = bench if which == "benchmark" else random_model(np.random.default_rng(7))
    M, C1, K0, K2 = model
    speeds = np.linspace(0.0, 10.0, 41)
    ev, vec = eigen.eigenvalues(*model, G, speeds, vectors=True)
    assert vec.shape == (41, 4, 4) and vec.dtype == np.complex128
    for i, v in enumerate(speeds):
        A = state_matrix(*model, G, v)
        X, s = vec[i], ev[i]
        # first-order form: A x = s x, columns unit norm
        resid = np.abs(A @ X - X * s[None, :]).max()
        assert resid < 1e-12 * np.linalg.norm(A, 2)
        np.testing.assert_allclose(np.linalg.norm(X, axis=0), 1.0, rtol=1e-14)
        # state order [phi, delta, phidot, deltadot]: velocities are s * q
        np.testing.assert_allclose(X[2:], X[:2] * s[None, :], atol=1e-14)
        # second-order form: (M s^2 + v C1 s + K) u = 0
        K = G * K0 + v * v * K2
        for j in range(4):
            P = M * s[j] ** 2 + v * C1 * s[j] + K
            assert np.abs(P @ X[:2, j]).max() < 1e-12 * np.abs(P).max() * max(1.0, abs(s[j]))
        # normalisation: the largest-modulus component is real and positive
        big = X[np.abs(X).argmax(axis=0), np.arange(4)]
        assert (big.imag == 0).all() and (big.real > 0).all()


def test_eigenvectors_equal_numpy_up_to_phase(bench):
    speeds = np.array([1.0, 3.0, 5.0, 8.0])
    ev, vec = eigen.eigenvalues(*bench, G, speeds, vectors=True)
    for i, v in enumerate(speeds):
        w, V = np.linalg.eig(state_matrix(*bench, G, v))
        for j in range(4):
            k = np.argmin(np.abs(w - ev[i, j]))
            assert abs(abs(np.vdot(V[:, k], vec[i, :, j])) - 1.0) < 1e-12


def test_decoupled_repeated_root_gets_independent_vectors():
    """M, C1, K all diagonal and equal per axis: each root is double with a
    two-dimensional eigenspace; the two columns must span it."""
    I = np.eye(2)
    ev, vec = eigen.eigenvalues(I, I, -I, 0 * I, 1.0, 0.0, vectors=True)
    np.testing.assert_allclose(ev, [1, 1, -1, -1], atol=1e-15)
    assert abs(np.linalg.det(vec[:2, :2])) > 0.4 and abs(np.linalg.det(vec[:2, 2:])) > 0.4


# -- the quartic solver on hard polynomials -------------------------------------

@pytest.mark.parametrize("roots,tol", [
    ([4.0, 3.0, 2.0, 1.0], 1e-14),
    ([1e3, 2.0, 1e-3, -1.0], 1e-13),           # spread magnitudes
    ([3e5, 0.25, -0.24, 8e-10], 1e-9),         # three decades apart
    ([2 + 1j, 2 - 1j, -1e-4, -5e2], 1e-12),
    ([1j, -1j, 3j, -3j], 1e-14),               # v = 0 oscillatory pairs
    ([5.0, 3.0, -3.0, -5.0], 1e-15),           # v = 0 +- pairs
    ([0.0, 0.0, 1.0, 2.0], 1e-15),             # zero roots
])
def test_quartic_known_roots(roots, tol):
    roots = np.array(roots, dtype=complex)
    got = eigen.quartic_roots(np.real(np.poly(roots)))
    ref = match(got, roots)
    assert np.all(np.abs(got - ref) <= tol * np.maximum(np.abs(ref), 1e-300) + 1e-300)


@pytest.mark.parametrize("roots,tol", [
    ([3.7829, 3.7829, -3.1, -6.6], 1e-6),      # weave-birth double root
    ([1.0, 1.0, -2.0, -2.0], 1e-7),
    ([5.0, 1.0, 1.0, -3.0], 1e-7),             # double root in the middle
    ([2 + 1j, 2 - 1j, 2 + 1j, 2 - 1j], 1e-7),
    ([1.0, 1.0, 1.0, 1.0], 1e-3),              # quadruple: eps**(1/4)
])
def test_quartic_multiple_roots_to_their_conditioning(roots, tol):
    roots = np.array(roots, dtype=complex)
    got = eigen.quartic_roots(np.real(np.poly(roots)))
    assert np.all(np.abs(got - match(got, roots)) < tol * np.abs(roots).max())
    # and the sum of the roots (well conditioned) is exact to rounding
    assert abs(got.sum() - roots.sum()) < 1e-12 * np.abs(roots).max()


def test_quartic_against_mpmath_random():
    import mpmath as mp  # ships with sympy, a test dependency: fail, never skip
    mp.mp.dps = 40
    rng = np.random.default_rng(3)
    for _ in range(200):
        c = np.r_[1.0, rng.normal(size=4) * 10.0 ** rng.uniform(-4, 4, 4)] * 10 ** rng.uniform(-3, 3)
        ref = np.array([complex(z) for z in mp.polyroots([mp.mpf(x) for x in c],
                                                          maxsteps=400, extraprec=300)])
        got = eigen.quartic_roots(c)
        npy = np.roots(c)
        ours = np.abs(got - match(got, ref)) / np.abs(match(got, ref))
        theirs = np.abs(npy - match(npy, ref)) / np.abs(match(npy, ref))
        # no worse than LAPACK on the companion matrix (up to a small factor)
        assert ours.max() <= 100 * max(theirs.max(), 1e-15)


def _hard_quartics(rng):
    """Near-double real roots and complex pairs (separation 1e-9..1e-2
    relative) and roots spread over 12 decades, with their kind."""
    for _ in range(25):
        a, d = rng.uniform(-5, 5), 10 ** rng.uniform(-9, -2)
        yield "near-double real", np.poly([a, a * (1 + d) + d, rng.uniform(-8, 8),
                                           rng.uniform(-8, 8)])
        z = complex(rng.uniform(-3, 3), rng.uniform(0.1, 3))
        w = z * (1 + 10 ** rng.uniform(-9, -2))
        yield "near-double complex", np.real(np.poly([z, np.conj(z), w, np.conj(w)]))
        yield "spread real", np.poly(rng.choice([-1, 1], 4) * 10 ** rng.uniform(-6, 6, 4))
        z = complex(*(10 ** rng.uniform(-4, 4, 2)))
        yield "spread mixed", np.real(np.poly([z, np.conj(z),
                                               *(rng.choice([-1, 1], 2) * 10 ** rng.uniform(-4, 4, 2))]))


# Worst error in units of eps x the root's condition number, as measured
# (LAPACK's np.roots in brackets): near-double real 1.4 (8.4), near-double
# complex 92 (1.2: the closed form loses up to two digits more there), spread
# real 0.73 (78,000), spread mixed 0.80 (34). Limits: 3-10x the measurement.
CONDITIONED_LIMIT = {"near-double real": 10.0, "near-double complex": 300.0,
                     "spread real": 5.0, "spread mixed": 5.0}


def test_quartic_hard_roots_to_their_conditioning():
    """mpmath at 40 digits on the exact double coefficients is the oracle; each
    root's error is measured against eps * cond, cond = sum |c_k| |z|^k /
    (|z| |p'(z)|). (bm_eigen.c's former Newton polish of the roots changed
    12 of 1,500 such results against mpmath, 9 for the worse: dropped.)"""
    import mpmath as mp
    mp.mp.dps = 40
    eps = np.finfo(float).eps
    worst = dict.fromkeys(CONDITIONED_LIMIT, 0.0)
    for kind, c in _hard_quartics(np.random.default_rng(11)):
        ref = np.array([complex(z) for z in mp.polyroots([mp.mpf(float(x)) for x in c],
                                                          maxsteps=400, extraprec=300)])
        got = eigen.quartic_roots(c)
        exact = match(got, ref)
        cond = np.abs(exact) ** -1 * np.polyval(np.abs(c), np.abs(exact)) / np.abs(
            np.polyval(np.polyder(c), exact))
        err = np.abs(got - exact) / np.abs(exact) / (eps * cond)
        worst[kind] = max(worst[kind], err.max())
    assert all(worst[k] < CONDITIONED_LIMIT[k] for k in worst), worst


# -- interface -------------------------------------------------------------------

def test_shapes(bench):
    assert eigen.eigenvalues(*bench, G, 3.0).shape == (4,)
    ev, vec = eigen.eigenvalues(*bench, G, 3.0, vectors=True)
    assert ev.shape == (4,) and vec.shape == (4, 4)
    ev, vec = eigen.eigenvalues(*bench, G, [], vectors=True)
    assert ev.shape == (0, 4) and vec.shape == (0, 4, 4)
    ev = eigen.eigenvalues(*(m.tolist() for m in bench), G, [1, 2, 3])  # lists, ints
    assert ev.shape == (3, 4)


def test_eigenvalues_release_the_gil(bench):
    """Python runs in another thread during a long call (see gil_probe.py).
    Measured on 2 shared cores: the call 0.3 s, the longest stall of the
    other thread 0.01-0.02 s; the control stalls it 0.19 of its 0.20 s."""
    speeds = np.linspace(0, 10, 400_000)
    duration, stall = longest_stall(lambda: eigen.eigenvalues(*bench, G, speeds))
    assert duration > 0.1, duration
    assert stall < 0.5 * duration, (stall, duration)
    duration, stall = longest_stall(holds_the_gil)  # the probe does see a held GIL
    assert stall > 0.5 * duration, (stall, duration)


def test_concurrent_calls_agree(bench):
    """Calls running at once in four threads share no state."""
    speeds = np.linspace(0, 10, 20000)
    ref = eigen.eigenvalues(*bench, G, speeds)
    out = [None] * 4

    def work(k):
        out[k] = eigen.eigenvalues(*bench, G, speeds)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for o in out:
        np.testing.assert_array_equal(o, ref)


@pytest.mark.parametrize("arg", ["M", "C1", "K0", "K2"])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_matrix_names_argument(bench, arg, bad):
    mats = dict(zip(("M", "C1", "K0", "K2"), (m.copy() for m in bench)))
    mats[arg][1, 1] = bad
    with pytest.raises(ValueError, match=rf"'{arg}'.*NaN or inf"):
        eigen.eigenvalues(mats["M"], mats["C1"], mats["K0"], mats["K2"], G, [1.0])


def test_bad_speeds_and_g_name_argument(bench):
    with pytest.raises(ParameterError, match="'speeds'.*NaN or inf"):
        eigen.eigenvalues(*bench, G, [1.0, np.nan])
    with pytest.raises(ParameterError, match="'speeds'.*NaN or inf"):
        eigen.eigenvalues(*bench, G, np.inf)
    with pytest.raises(ParameterError, match="'speeds'.*1-D"):
        eigen.eigenvalues(*bench, G, np.ones((2, 2)))
    with pytest.raises(ParameterError, match="'g'"):
        eigen.eigenvalues(*bench, np.nan, [1.0])
    with pytest.raises(ParameterError, match="'g'.*scalar"):
        eigen.eigenvalues(*bench, [9.81, 9.81], [1.0])
    with pytest.raises(ParameterError, match="'speeds'.*real"):
        eigen.eigenvalues(*bench, G, ["fast"])


def test_bad_shapes_name_argument(bench):
    M, C1, K0, K2 = bench
    with pytest.raises(ParameterError, match=r"'C1'.*shape \(2, 2\)"):
        eigen.eigenvalues(M, np.zeros((3, 3)), K0, K2, G, [1.0])
    with pytest.raises(ParameterError, match=r"'K2'.*shape"):
        eigen.eigenvalues(M, C1, K0, np.zeros(4), G, [1.0])
    with pytest.raises(ParameterError, match="'K0'.*real"):
        eigen.eigenvalues(M, C1, K0 + 1j, K2, G, [1.0])


@pytest.mark.parametrize("M,what", [
    ([[1.0, 0.0], [0.0, -1.0]], "not positive definite"),
    ([[1.0, 2.0], [2.0, 1.0]], "not positive definite"),
    ([[0.0, 0.0], [0.0, 0.0]], "positive definite"),
    ([[1.0, 0.5], [0.4, 1.0]], "not symmetric"),
    ([[1.0, 1.0], [1.0, 1.0 + 1e-14]], "nearly singular"),
])
def test_mass_matrix_must_be_positive_definite(bench, M, what):
    _, C1, K0, K2 = bench
    with pytest.raises(ParameterError, match=f"'M'.*{what}"):
        eigen.eigenvalues(M, C1, K0, K2, G, [1.0])


def test_errors_are_value_errors_and_json_safe(bench):
    try:
        eigen.eigenvalues(np.eye(2) * np.nan, *bench[1:], G, [1.0])
    except ValueError as exc:
        assert exc.parameter == "M"
        json.dumps(str(exc))
    else:
        pytest.fail("no error")


# -- every native entry point: wrong shapes, sizes, dtypes refused before any
# memory is read; read-only and non-contiguous arrays accepted (issue 7.1) ----

def _model_args(bench):
    M, C1, K0, K2 = bench
    return [M, C1, K0, K2]


ENTRY_POINTS = {
    "eigenvalues": lambda m, g, v: eigen.eigenvalues(*m, g, v),
    "eigen_checked": lambda m, g, v: eigen.eigen_checked(*m, g, v)[0],
    "charpoly": lambda m, g, v: eigen.charpoly(*m, g, v),
}
NAMES = ("M", "C1", "K0", "K2")
WRONG_MATRICES = [np.eye(1), np.eye(3), np.ones(4), np.ones((2, 2, 1)), np.eye(2) + 0.5j,
                  np.array([["1", "0"], ["0", "1"]]), np.zeros((0, 2))]


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
@pytest.mark.parametrize("slot", range(4))
@pytest.mark.parametrize("bad", range(len(WRONG_MATRICES)))
def test_entry_points_refuse_wrong_matrices(bench, entry, slot, bad):
    args = _model_args(bench)
    args[slot] = WRONG_MATRICES[bad]
    with pytest.raises(ParameterError) as info:
        ENTRY_POINTS[entry](args, 9.81, np.array([1.0, 2.0]))
    assert info.value.parameter == NAMES[slot]


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
@pytest.mark.parametrize("speeds", [np.ones((2, 2)), np.array([1.0 + 0.5j]),
                                    np.array(["1.0"])])
def test_entry_points_refuse_wrong_speeds(bench, entry, speeds):
    with pytest.raises(ParameterError) as info:
        ENTRY_POINTS[entry](_model_args(bench), 9.81, speeds)
    assert info.value.parameter == "speeds"


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
@pytest.mark.parametrize("g", [9.81 + 1j, np.complex128(9.81), "9.81", [9.81, 9.81]])
def test_entry_points_refuse_a_g_that_is_not_a_real_scalar(bench, entry, g):
    with pytest.raises((ParameterError, TypeError)) as info:
        ENTRY_POINTS[entry](_model_args(bench), g, np.array([1.0]))
    if isinstance(info.value, ParameterError):
        assert info.value.parameter == "g"


def test_complex_input_is_refused_never_cut_to_its_real_part(bench):
    M, C1, K0, K2 = bench
    with pytest.raises(ParameterError, match="'speeds'.*real"):
        eigen.eigenvalues(M, C1, K0, K2, 9.81, np.array([1.0, 2.0]) + 0j)
    with pytest.raises(ParameterError, match="'C1'.*real"):
        eigen.eigenvalues(M, C1 + 0j, K0, K2, 9.81, [1.0])
    with pytest.raises(ParameterError, match="'coeffs'.*real"):
        eigen.quartic_roots(np.ones(5) + 0j)


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
def test_entry_points_accept_read_only_and_strided_arrays(bench, entry):
    """The same numbers as fresh contiguous arrays, to the last bit."""
    speeds = np.linspace(0.0, 10.0, 7)
    ref = ENTRY_POINTS[entry](_model_args(bench), 9.81, speeds)
    read_only = []
    for a in _model_args(bench):
        b = a.copy()
        b.setflags(write=False)
        read_only.append(b)
    wide = [np.zeros((4, 6)) for _ in range(4)]
    for w, a in zip(wide, _model_args(bench)):
        w[::2, ::3] = a
    strided = [w[::2, ::3] for w in wide]
    transposed = [np.asfortranarray(a) for a in _model_args(bench)]
    broadcast = np.broadcast_to(speeds[:1], (3,))  # read-only, stride 0
    sparse = np.zeros(14)
    sparse[::2] = speeds
    for matrices, v in ((read_only, speeds), (strided, sparse[::2]),
                        (transposed, speeds)):
        assert not all(m.flags.c_contiguous for m in matrices) or not matrices[0].flags.writeable
        np.testing.assert_array_equal(ENTRY_POINTS[entry](matrices, 9.81, v), ref)
    np.testing.assert_array_equal(ENTRY_POINTS[entry](read_only, 9.81, broadcast),
                                  np.repeat(ref[:1], 3, axis=0))


def test_quartic_roots_refuses_wrong_shapes_and_accepts_views():
    for bad in (np.ones(4), np.ones((2, 6)), np.ones((1, 2, 5))):
        with pytest.raises(ParameterError, match="'coeffs'.*shape"):
            eigen.quartic_roots(bad)
    c = np.array([[1.0, -10.0, 35.0, -50.0, 24.0]])  # roots 4, 3, 2, 1
    ref = eigen.quartic_roots(c)
    ro = c.copy()
    ro.setflags(write=False)
    wide = np.zeros((1, 10))
    wide[:, ::2] = c
    for view in (ro, wide[:, ::2], np.asfortranarray(np.repeat(c, 3, axis=0))[:1]):
        np.testing.assert_array_equal(eigen.quartic_roots(view), ref)
