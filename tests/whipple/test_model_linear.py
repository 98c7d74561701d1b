"""Linearised Whipple bicycle: published matrices, crown radii, and an independent route."""
import numpy as np
import pytest

from bikemodels.whipple.parameters import WhippleParameters
from bikemodels.whipple import Whipple

from tests.oracles import published
from tests.oracles.whipple_oracle import Bicycle


def _close(actual, expected, rel):
    """Entry-wise relative agreement; zero entries against the matrix's scale."""
    scale = np.maximum(np.abs(expected), np.abs(expected).max())
    return np.all(np.abs(actual - expected) <= rel * scale)


@pytest.fixture(scope="module")
def benchmark():
    return Whipple().linear_matrices()


@pytest.mark.parametrize("name", ["M", "C1", "K0", "K2"])
def test_meijaard_matrices_to_1e12(benchmark, name):
    expected = published.matrix(name)
    actual = getattr(benchmark, name)
    rel = np.abs(actual - expected) / np.where(expected == 0, np.abs(expected).max(), np.abs(expected))
    assert rel.max() < 1e-12, f"{name}: worst relative error {rel.max():.2e}\n{actual}"


def test_zero_crown_is_the_knife_edge_limit(benchmark):
    """A vanishing crown radius approaches the knife edge continuously (linear in rc)."""
    for eps in (1e-6, 1e-9):
        crowned = Whipple().with_crowns(rear=eps, front=eps).linear_matrices()
        for name in ("M", "C1", "K0", "K2"):
            a, b = getattr(crowned, name), getattr(benchmark, name)
            assert _close(a, b, 100 * eps), name
            if name == "K0":
                assert not np.array_equal(a, b), "the crown radius must reach the equations"


def test_rear_crown_gravity_roll_stiffness_closed_form():
    """A rear crown lifts the rear end of the roll axis to the crown centre.

    The roll axis runs from the rear crown centre (height rcR) to the front
    contact (height 0); gravity's roll stiffness is -sum m_i * (height of the
    mass above that axis). Nothing else changes at first order for a rear
    crown, since the contact material point stays the instantaneous axis.
    """
    p = WhippleParameters.benchmark()
    rcR = 0.3
    knife = Whipple(p).linear_matrices()
    crowned = Whipple(p.with_crowns(rear=rcR)).linear_matrices()
    bodies = [(p.mR, 0.0, -p.rR), (p.mB, p.xB, p.zB), (p.mH, p.xH, p.zH), (p.mF, p.w, -p.rF)]
    expected = sum(m * z + m * rcR * (1 - x / p.w) for m, x, z in bodies)
    assert crowned.K0[0, 0] == pytest.approx(expected, rel=1e-13)
    assert np.allclose(crowned.M, knife.M, rtol=1e-13, atol=0)
    assert np.allclose(crowned.C1, knife.C1, rtol=1e-12, atol=1e-13)
    assert np.allclose(crowned.K2, knife.K2, rtol=1e-12, atol=1e-13)


def _lateral_jacobian_by_central_differences(bike, speed, h=1e-6):
    """d(y')/dy for y = [roll, steer, roll rate, steer rate] of the nonlinear RHS."""
    q0, u0 = bike.upright_state(speed)
    y0 = bike.reduced_state(q0, u0)
    names = bike.state_names
    lateral = [names.index(n) for n in ("roll", "steer", "u_roll", "u_steer")]
    rows = []
    for j in lateral:
        step = np.zeros_like(y0)
        step[j] = h
        ydot_plus = bike.native.state_derivative(y0 + step, bike.p, q_guess=q0)[0]
        ydot_minus = bike.native.state_derivative(y0 - step, bike.p, q_guess=q0)[0]
        rows.append((ydot_plus - ydot_minus)[lateral] / (2 * h))
    return np.array(rows).T


@pytest.mark.parametrize("crowns", [(0.3, 0.0), (0.0, 0.05), (0.02, 0.4), (0.45, 0.6)])
@pytest.mark.parametrize("speed", [0.5, 4.0, 8.0])
def test_linear_matrices_match_nonlinear_model(crowns, speed):
    """Another route: central differences of the native nonlinear RHS
    (measured 5.3e-12 of the largest entry)."""
    bike = Whipple().with_crowns(rear=crowns[0], front=crowns[1])
    exact = bike.linear_matrices().state_matrix(speed)
    numeric = _lateral_jacobian_by_central_differences(bike, speed)
    assert np.abs(numeric - exact).max() <= 5e-11 * np.abs(exact).max()


def test_front_crown_changes_steer_stiffness_not_inertia():
    """A front crown moves the front contact sideways with lean and steer:
    only K0 changes, by what the potential energy of the independent
    geometry (whipple_oracle.py) says; its roll entry in closed form, as for
    the rear crown: the front end of the roll axis rises to rcF, so
    dK0_roll,roll = rcF * sum m_i x_i / w."""
    rcF = 0.05
    p = WhippleParameters.benchmark()
    knife = Whipple(p).linear_matrices()
    crowned = Whipple(p.with_crowns(front=rcF)).linear_matrices()
    for name in ("M", "C1", "K2"):  # measured: bit-identical
        assert np.allclose(getattr(crowned, name), getattr(knife, name), rtol=1e-13, atol=0), name
    change = crowned.K0 - knife.K0  # entries 0.15 .. 1.6
    expected = (Bicycle(p.with_crowns(front=rcF).to_dict()).gravity_stiffness()
                - Bicycle(p.to_dict()).gravity_stiffness()) / p.g
    # measured 4e-8 of the change (the oracle's finite differences)
    assert np.abs(change - expected).max() < 5e-7 * np.abs(expected).max()
    bodies = [(p.mR, 0.0), (p.mB, p.xB), (p.mH, p.xH), (p.mF, p.w)]
    assert change[0, 0] == pytest.approx(rcF * sum(m * x for m, x in bodies) / p.w, rel=1e-12)


def test_steady_motion_loads_balance_weight():
    """In upright running the normal loads carry the weight and no friction acts."""
    p = WhippleParameters.benchmark().with_crowns(rear=0.1, front=0.2)
    bike = Whipple(p)
    red = bike.reduced_linear_system(5.0)
    lam = red.multipliers
    weight = (p.mR + p.mB + p.mH + p.mF) * p.g
    assert -(lam[0] + lam[1]) == pytest.approx(weight, rel=1e-13)
    assert np.abs(lam[2:]).max() < 1e-10 * weight
    # Static front load from the moment balance about the rear contact.
    moment = p.mB * p.xB + p.mH * p.xH + p.mF * p.w
    assert -lam[1] == pytest.approx(moment * p.g / p.w, rel=1e-12)


def test_benchmark_characteristic_speeds():
    result = Whipple().stability(np.linspace(0.0, 10.0, 1001))
    assert result.weave_speed == pytest.approx(published.characteristic("weave_speed"), abs=1e-9)
    assert result.capsize_speed == pytest.approx(published.characteristic("capsize_speed"), abs=1e-9)
    assert result.double_root_speed == pytest.approx(
        published.characteristic("double_root_speed"), abs=1e-9)


def test_rear_crown_makes_weave_less_and_capsize_more_stable():
    """The crowned-wheel paper: rear crown 0.3 m on the benchmark, front a disc (knife edge)."""
    speeds = np.linspace(0.0, 15.0, 1501)
    knife = Whipple().stability(speeds)
    crowned = Whipple().with_crowns(rear=0.3).stability(speeds)
    assert crowned.weave_speed > knife.weave_speed + 0.5  # 4.29 -> 5.05 m/s
    # No capsize instability at all below 15 m/s: a real root passes through
    # zero only where det(g K0 + v^2 K2) = 0, and for 0.3 m it has no zero.
    assert crowned.capsize_speed is None
    m = Whipple().with_crowns(rear=0.3).linear_matrices()
    assert all(np.linalg.det(m.g * m.K0 + v * v * m.K2) > 0 for v in speeds)
    # A small crown keeps a capsize speed, raised (6.02 -> 6.72 m/s at 0.02 m).
    small = Whipple().with_crowns(rear=0.02).stability(speeds)
    assert small.capsize_speed > knife.capsize_speed + 0.5
    # Weave less stable: its real part is larger; capsize: smaller -- over
    # the speeds where the modes decide stability (here from 2.6 m/s on;
    # below, both are far from stable and the curves cross).
    both = slice(np.searchsorted(speeds, 3.0), None)
    weave_k = knife.mode_values("weave")[both, 0].real
    weave_c = crowned.mode_values("weave")[both, 0].real
    assert np.all(weave_c > weave_k)
    capsize_k = knife.mode_values("capsize")[both, 0].real
    capsize_c = crowned.mode_values("capsize")[both, 0].real
    assert np.all(capsize_c < capsize_k)


def test_contact_rolls_sideways_on_the_crown():
    """Upright, leaning at rate w moves the rear contact sideways at rcR * w (no slip)."""
    for rcR in (0.0, 0.1, 0.6):  # knife edge, tyre, barrel roller wider than the wheel
        bike = Whipple().with_crowns(rear=rcR)
        q, u = bike.upright_state(0.0, roll_rate=1.0)
        assert u[bike.coordinate_names.index("y")] == pytest.approx(rcR, abs=1e-15)


def test_roll_and_steer_torques_enter_as_meijaards_f():
    """f = [T_phi, T_delta]: the lateral input matrix is the identity, any crowns."""
    bike = Whipple().with_crowns(rear=0.2, front=0.1)
    red = bike.reduced_linear_system(4.0)
    roll, steer = bike.coordinate_names.index("roll"), bike.coordinate_names.index("steer")
    rows = [red.independent_speeds.index(roll), red.independent_speeds.index(steer)]
    assert np.allclose(red.input_matrix[rows][:, :2], np.eye(2), rtol=0, atol=1e-13)


@pytest.mark.parametrize("crowns", [(0.0, 0.0), (0.3, 0.0), (0.0, 0.02),
                                    (0.0, 0.05),  # a real root crosses where a pair splits
                                    (0.0, 0.1), (0.05, 0.05)])
def test_reported_crossings_are_genuine_zeros(crowns):
    """Every critical speed is a speed where some eigenvalue's real part is zero.

    With a front crown the weave pair collides with the capsize root (labels
    swap where the labelled real part jumps): such a jump is no crossing.
    """
    from bikemodels.whipple import stability

    bike = Whipple().with_crowns(rear=crowns[0], front=crowns[1])
    speeds = np.linspace(0.0, 15.0, 1501)
    result = bike.stability(speeds)
    m = bike.linear_matrices()
    for crossing in result.crossings:
        roots = stability.eigenvalues(m.M, m.C1, m.K0, m.K2, m.g, [crossing.speed])[0]
        assert np.abs(roots.real).min() < 1e-8, crossing
    # and none is missing: numpy's count of roots with a positive real part
    # changes on the grid by 2 per complex pair and 1 per real root crossing
    A = [m.state_matrix(v) for v in speeds]
    unstable = np.array([(np.linalg.eigvals(a).real > 0).sum() for a in A])
    expected = np.abs(np.diff(unstable)).sum()
    found = 0
    for crossing in result.crossings:
        roots = stability.eigenvalues(m.M, m.C1, m.K0, m.K2, m.g, [crossing.speed])[0]
        found += 1 if roots[np.abs(roots.real).argmin()].imag == 0 else 2
    assert found == expected, (result.crossings, expected)
    # and stability itself, from the roots alone, agrees with the stable ranges
    for v in np.linspace(0.05, 14.95, 60):
        stable = stability.eigenvalues(m.M, m.C1, m.K0, m.K2, m.g, [v])[0].real.max() < 0
        inside = any(lo < v < hi for lo, hi in result.stable_ranges)
        assert stable == inside, v
