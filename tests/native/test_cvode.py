"""The compiled integrators on problems with known answers (codegen/stiff_test.py).

CVODE (method="stiff") and Dormand-Prince (method="dp5") converge as their
tolerance is tightened; CVODE solves the standard stiff problems (Robertson,
Van der Pol with mu = 1e3) as scipy's Radau does at tight tolerance; the
fixed-step ROS2 plant converges at order 2 and is stable on stiff states.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bikemodels._native.stiff_test import NativeModel, NativeModelError

ROBERTSON = (0.04, 3e7, 1e4)


@pytest.fixture(scope="module")
def model():
    return NativeModel()


def robertson(_, y):
    a, b, c = y
    k1, k2, k3 = ROBERTSON
    return [-k1 * a + k3 * b * c, k1 * a - k3 * b * c - k2 * b * b, k2 * b * b]


def robertson_jacobian(_, y):
    a, b, c = y
    k1, k2, k3 = ROBERTSON
    return [[-k1, k3 * c, k3 * b], [k1, -k3 * c - 2 * k2 * b, -k3 * b], [0, 2 * k2 * b, 0]]


@pytest.fixture(scope="module")
def robertson_reference():
    """scipy Radau at rtol 1e-12 on the hand-written equations (not our RHS)."""
    t = np.array([0.0, 1e-4, 1e-2, 1.0, 10.0, 1e2, 1e3, 1e4, 4e4])
    sol = solve_ivp(robertson, (0, t[-1]), [1.0, 0.0, 0.0], method="Radau", rtol=1e-12,
                    atol=1e-20, t_eval=t, jac=robertson_jacobian)
    return t, sol.y.T


@pytest.mark.parametrize("method", ["stiff", "dp5"])
def test_error_is_proportional_to_the_tolerance(model, method):
    """Harmonic oscillator s = cos t: the global error falls with the tolerance at
    the rate the methods' order and error control predict."""
    p = np.zeros(4)
    y0 = np.array([1.0, 0.0, 1.0, 0.0, 0.0])
    t = np.linspace(0.0, 10.0, 21)
    tols = np.array([1e-4, 1e-6, 1e-8])
    errors = []
    for tol in tols:
        y, _ = model.integrate(y0, t, p, rtol=tol, atol=tol * 1e-2, method=method)
        errors.append(np.abs(y[:, 0] - np.cos(t)).max())
    slopes = np.diff(np.log10(errors)) / np.diff(np.log10(tols))
    # A local error test of order q gives a global error ~ tol^(q / (q + 1)):
    # CVODE runs orders 4-5 here (0.80-0.83), DP5 extrapolates (order 5, ~1).
    # measured: stiff 0.81, 0.86; dp5 1.09, 1.01
    assert np.all((slopes > 0.72) & (slopes < 1.2)), slopes
    assert errors[-1] < 1e-5


def test_robertson_matches_radau(model, robertson_reference):
    t, ref = robertson_reference
    p = np.array([0.0, *ROBERTSON])
    y0 = np.array([0.0, 0.0, 1.0, 0.0, 0.0])  # oscillator at rest: stays there
    y, info = model.integrate(y0, t, p, rtol=1e-10, atol=1e-16, method="stiff")
    rel = np.abs(y[:, 2:] - ref) / np.maximum(np.abs(ref), 1e-30)
    assert rel[1:].max() < 1e-6  # measured 3e-8 (b is 1e-5 of a: the hard one)
    assert np.abs(y[:, 2:].sum(axis=1) - 1.0).max() < 1e-12  # BDF keeps linear invariants
    assert info["steps"] < 3000  # measured ~1000: a stiff method's step count


def test_our_linear_solver_and_sundials_give_the_same_solution(model, robertson_reference):
    """CVODE's Newton systems by our row-major LU (bm_cvode_dense.c) or by
    SUNDIALS' dense solver: the same pivoting, so the same answer to the
    tolerance (the step sequences may differ by rounding)."""
    t, ref = robertson_reference
    p = np.array([0.0, *ROBERTSON])
    y0 = np.array([0.0, 0.0, 1.0, 0.0, 0.0])
    runs = {solver: model.integrate(y0, t, p, rtol=1e-10, atol=1e-16, method="stiff",
                                    linear_solver=solver) for solver in ("ours", "sundials")}
    for y, info in runs.values():
        rel = np.abs(y[:, 2:] - ref) / np.maximum(np.abs(ref), 1e-30)
        assert rel[1:].max() < 1e-6 and info["jacobians"] > 0
    ours, theirs = runs["ours"][0], runs["sundials"][0]
    assert np.abs(ours[:, 2:] - theirs[:, 2:]).max() < 1e-9
    with pytest.raises(ValueError, match="linear_solver must be 'ours' or 'sundials'"):
        model.integrate(y0, t, p, method="stiff", linear_solver="lapack")


def test_robertson_is_out_of_reach_of_the_explicit_method(model):
    """DP5's stability limit on b (h < ~3e-4 s at b's time constant) exhausts its budget."""
    p = np.array([0.0, *ROBERTSON])
    y0 = np.array([0.0, 0.0, 1.0, 0.0, 0.0])
    with pytest.raises(NativeModelError, match="maximum number of steps"):
        model.integrate(y0, [0.0, 100.0], p, rtol=1e-6, atol=1e-10, method="dp5",
                        max_steps=20_000)
    _, info = model.integrate(y0, [0.0, 100.0], p, rtol=1e-6, atol=1e-10, method="stiff")
    assert info["steps"] < 1000


def test_van_der_pol_stiff_matches_radau(model):
    mu = 1e3
    t = np.linspace(0.0, 1000.0, 11)  # the first relaxation jump is near t = 807
    ref = solve_ivp(lambda _, y: [y[1], mu * (1 - y[0] ** 2) * y[1] - y[0]], (0, 1000),
                    [2.0, 0.0], method="Radau", rtol=1e-11, atol=1e-12, t_eval=t,
                    jac=lambda _, y: [[0, 1], [-2 * mu * y[0] * y[1] - 1, mu * (1 - y[0] ** 2)]])
    p = np.array([mu, 0.0, 0.0, 0.0])
    y, info = model.integrate([2.0, 0.0, 1.0, 0.0, 0.0], t, p, rtol=1e-10, atol=1e-12,
                              method="stiff")
    assert np.abs(y[:, 0] - ref.y[0]).max() < 1e-6  # measured 1.2e-7 (a steep jump inside)
    assert info["jacobians"] > 0 and info["steps"] < 20_000


@pytest.mark.parametrize("method", ["dp5", "stiff"])
def test_max_step_bounds_the_variable_steps(model, method):
    # the harmonic oscillator over 2 s: free steps, then at most 10 ms each
    p, y0 = np.zeros(4), np.array([1.0, 0.0, 1.0, 0.0, 0.0])
    _, free = model.integrate(y0, [0.0, 2.0], p, method=method, rtol=1e-6, atol=1e-9)
    Y, capped = model.integrate(y0, [0.0, 2.0], p, method=method, rtol=1e-6, atol=1e-9,
                                max_step=0.01)
    assert free["steps"] < 200 <= capped["steps"]
    assert Y[-1, 0] == pytest.approx(np.cos(2.0), abs=1e-5)
    with pytest.raises(ValueError, match="max_step"):
        model.integrate(y0, [0.0, 2.0], p, method=method, max_step=-1.0)


def test_fixed_step_converges_at_order_two(model):
    p = np.zeros(4)
    y0 = np.array([1.0, 0.0, 1.0, 0.0, 0.0])
    errors = []
    for dt in (0.04, 0.02, 0.01):
        plant = model.plant(y0, p, rtol=0.0)  # the method's own order, no control
        for _ in range(int(round(2.0 / dt))):
            plant.step(dt)
        errors.append(abs(plant.y[0] - np.cos(2.0)))
    orders = np.log2(np.array(errors[:-1]) / errors[1:])
    assert np.all((orders > 1.85) & (orders < 2.2)), orders  # measured 1.96, 1.99


def test_fixed_step_keeps_order_two_with_an_old_jacobian(model):
    """ROS2 is a W-method: order 2 with any matrix in W. Van der Pol (mu = 1,
    so the Jacobian changes along the orbit) with the first call's Jacobian
    kept for all calls (a tolerance no substep fails)."""
    p = np.array([1.0, 0.0, 0.0, 0.0])
    y0 = np.array([2.0, 0.0, 1.0, 0.0, 0.0])
    ref = solve_ivp(lambda t, y: [y[1], (1 - y[0] ** 2) * y[1] - y[0]], (0, 2), y0[:2],
                    method="Radau", rtol=1e-13, atol=1e-13).y[0, -1]
    errors = []
    for dt in (0.02, 0.01, 0.005):
        plant = model.plant(y0, p, rtol=1.0, atol=1e3, jacobian_reuse=1_000_000)
        for _ in range(int(round(2.0 / dt))):
            plant.step(dt)
        assert plant.stats["jacobians"] == 1
        errors.append(abs(plant.y[0] - ref))
    orders = np.log2(np.array(errors[:-1]) / errors[1:])
    # measured 1.92, 1.96 (errors 1.7-1.9 x those with a new Jacobian per call)
    assert np.all((orders > 1.85) & (orders < 2.2)), orders


def test_fixed_step_is_stable_and_accurate_on_stiff_states(model):
    """Robertson at dt = 0.01 s, ~1e5 times b's explicit stability limit (2 / (2 k2 b)).

    The Jacobian is frozen over one call: from the slow manifold one ROS2
    step per call is accurate; the fast initial transient from b = 0 needs
    substeps to be resolved.
    """
    p = np.array([0.0, *ROBERTSON])
    t = [0.0, 1e-2, 1.0]
    ref = solve_ivp(robertson, (0, 1), [1.0, 0.0, 0.0], method="Radau", rtol=1e-12,
                    atol=1e-20, t_eval=t, jac=robertson_jacobian).y.T
    on_manifold = model.plant(np.r_[0.0, 0.0, ref[1]], p, rtol=0.0)  # no error control:
    from_rest = model.plant([0.0, 0.0, 1.0, 0.0, 0.0], p, substeps=10, rtol=0.0)  # frozen J
    for _ in range(99):
        on_manifold.step(0.01)
    for _ in range(100):
        from_rest.step(0.01)
    assert from_rest.t == pytest.approx(1.0)
    assert (np.abs(on_manifold.x - ref[2]) / ref[2]).max() < 1e-4  # measured 1.3e-5
    assert (np.abs(from_rest.x - ref[2]) / ref[2]).max() < 1e-5  # measured 1.2e-6
    assert abs(on_manifold.x.sum() - 1.0) < 1e-12  # linear invariant kept
    assert from_rest.stats["jacobians"] == 100 and from_rest.stats["steps"] == 1000


def test_fixed_step_cost_is_fixed_without_error_control(model):
    plant = model.plant([1.0, 0.0, 1.0, 0.0, 0.0], np.array([1e3, *ROBERTSON]), substeps=3,
                        rtol=0.0)
    counts = []
    for _ in range(5):
        before = plant.stats["evaluations"]
        plant.step(1e-3, r=[0.5])
        counts.append(plant.stats["evaluations"] - before)
    ny = model.n_y
    # Jacobian: f(y) + ny columns; substeps: 2 each, the first reusing f(y); the end state: 1
    assert counts == [(1 + ny) + (2 * 3 - 1) + 1] * 5


@pytest.fixture(scope="module")
def robertson_at_one():
    """a, b, c at t = 1 from rest: scipy Radau at rtol 1e-12 (not our RHS)."""
    return solve_ivp(robertson, (0, 1), [1.0, 0.0, 0.0], method="Radau", rtol=1e-12,
                     atol=1e-20, t_eval=[1.0], jac=robertson_jacobian).y[:, -1]


def _one_call(plant, dt):
    """plant.step(dt); the Jacobians, accepted substeps and RHS it took."""
    before = dict(plant.stats)
    plant.step(dt)
    return tuple(plant.stats[k] - before[k] for k in ("jacobians", "steps", "evaluations"))


def test_fixed_step_error_control_resolves_the_fast_transient(model, robertson_at_one):
    """Robertson from rest at dt = 0.01 s in one substep per call: without
    control the frozen-Jacobian step misses b's initial transient (measured
    227 % off at t = 1); with the default control the steps there are redone
    at half size, within max_substeps per call, and land within 1e-4
    (measured 1.3e-5 with 117 substeps for 100 calls)."""
    p, ref = np.array([0.0, *ROBERTSON]), robertson_at_one
    plain = model.plant([0.0, 0.0, 1.0, 0.0, 0.0], p, rtol=0.0)
    ruled = model.plant([0.0, 0.0, 1.0, 0.0, 0.0], p, atol=1e-10)  # rtol 1e-3, 16 substeps
    ny, most = model.n_y, 0
    for _ in range(100):
        plain.step(0.01)
        jac, steps, evaluations = _one_call(ruled, 0.01)
        assert 1 <= jac <= 5 and 1 <= steps <= 16  # at most 1 + log2(16) Jacobians
        # f(y), ny per Jacobian, 2 per accepted substep, 1 per redone one
        assert evaluations == 1 + jac * ny + 2 * steps + (jac - 1)
        most = max(most, steps)
    assert (np.abs(plain.x - ref) / ref).max() > 0.5
    assert (np.abs(ruled.x - ref) / ref).max() < 1e-4
    assert ruled.stats["rejected"] > 0 and most > 1


def test_fixed_step_error_control_renews_an_old_jacobian(model, robertson_at_one):
    """The same transient with Jacobians kept for up to 10 calls: a substep
    the old one fails is redone with a new one first (then halved as
    before), so the run is as accurate with fewer Jacobians, and a call
    costs at most one substep more than the bound without reuse."""
    p, ref = np.array([0.0, *ROBERTSON]), robertson_at_one
    fresh = model.plant([0.0, 0.0, 1.0, 0.0, 0.0], p, atol=1e-10)
    kept = model.plant([0.0, 0.0, 1.0, 0.0, 0.0], p, atol=1e-10, jacobian_reuse=10)
    ny = model.n_y
    for _ in range(100):
        fresh.step(0.01)
        jac, steps, evaluations = _one_call(kept, 0.01)
        assert 0 <= jac <= 6 and 1 <= steps <= 16
        assert evaluations <= 1 + jac * ny + 2 * steps + jac
    assert (np.abs(kept.x - ref) / ref).max() < 1e-4
    assert kept.stats["jacobians"] < 0.5 * fresh.stats["jacobians"]
    with pytest.raises(ValueError, match="jacobian_reuse"):
        model.plant([0.0, 0.0, 1.0, 0.0, 0.0], p, jacobian_reuse=0)


def test_plant_rejects_bad_steps(model):
    plant = model.plant([1.0, 0.0, 1.0, 0.0, 0.0], np.zeros(4))
    with pytest.raises(ValueError, match="dt"):
        plant.step(0.0)
    with pytest.raises(ValueError, match="dt"):
        plant.step(float("nan"))
    with pytest.raises(ValueError, match="r must have shape"):
        plant.step(0.1, r=[1.0, 2.0])
    with pytest.raises(ValueError, match="substeps"):
        model.plant([1.0, 0.0, 1.0, 0.0, 0.0], np.zeros(4), substeps=0)
    with pytest.raises(ValueError, match="max_substeps"):
        model.plant([1.0, 0.0, 1.0, 0.0, 0.0], np.zeros(4), substeps=4, max_substeps=2)
    with pytest.raises(ValueError, match="rtol"):
        model.plant([1.0, 0.0, 1.0, 0.0, 0.0], np.zeros(4), rtol=float("nan"))
    with pytest.raises(ValueError, match="atol"):
        model.plant([1.0, 0.0, 1.0, 0.0, 0.0], np.zeros(4), atol=[1e-6, 1e-6])
    with pytest.raises(ValueError, match="atol"):
        model.plant([1.0, 0.0, 1.0, 0.0, 0.0], np.zeros(4), atol=0.0)


def test_failed_plant_step_keeps_the_state():
    """A step that fails (here: an infinite roll torque) raises and changes nothing."""
    from bikemodels._native.whipple_toroidal import NativeModelError as WhippleError
    from bikemodels.whipple import Whipple

    bike = Whipple()
    q, u = bike.upright_state(5.0, roll=0.05)
    plant = bike.native.plant(bike.reduced_state(q, u), bike.p, q_guess=q)
    plant.step(1e-3)
    before, q_before = plant.y, plant.q
    with pytest.raises(WhippleError, match="NaN or infinity"):
        plant.step(1e-3, r=[np.inf, 0.0, 0.0])
    assert np.array_equal(plant.y, before) and np.array_equal(plant.q, q_before)
    assert plant.t == pytest.approx(1e-3)
    plant.step(1e-3, r=[0.0, 0.0, 0.0])  # and goes on from there
