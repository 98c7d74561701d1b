"""The crowned Whipple model against an independent numpy derivation.

``whipple_oracle.py`` rebuilds the bicycle from Meijaard's upright geometry
with rotation matrices, puts each tyre's contact at the lowest point of its
torus and writes Lagrange's equations, without sympy or ``codegen/``. So
these tests catch a wrong mechanics statement in
``codegen/whipple_toroidal.py`` (a contact formula, a frame, an inertia),
which the generated-C and CasADi tests cannot: those compare two
evaluations of the same sympy expressions.

Measured agreement (benchmark with the crowns below): contact points and
constraint rows 1e-16..1e-15 (rounding), K0 1.2e-9 relative (the oracle's
finite-difference Hessian), M 4.5e-16, F 4e-10 and accelerations 1.6e-9
(the oracle's central differences in time). Each tolerance is about 10x
the worst measured value (stated at each assert).
"""
import numpy as np
import pytest

from bikemodels.whipple import Whipple

from tests.oracles.whipple_oracle import Bicycle, lowest_point_by_search, tyre_contact

# (rear, front) crown radii [m]: knife edges, each crown alone, both, and
# barrel rollers wider than the wheels (rR = 0.3, rF = 0.35).
CROWNS = [(0.0, 0.0), (0.3, 0.0), (0.0, 0.05), (0.1, 0.2), (0.45, 0.6)]


def _bike(crowns):
    bike = Whipple().with_crowns(rear=crowns[0], front=crowns[1])
    return bike, Bicycle(bike.parameters.to_dict())


def _moving_state(bike, seed):
    """A leaned, steered, yawed, moving state, made consistent by the model."""
    rng = np.random.default_rng(seed)
    q, u = bike.upright_state(rng.uniform(2, 6), roll=rng.uniform(-0.4, 0.4),
                              steer=rng.uniform(-0.6, 0.6), roll_rate=rng.uniform(-1, 1),
                              steer_rate=rng.uniform(-1, 1))
    q[[0, 1, 3, 6, 8]] = rng.uniform(-3, 3, 5)  # x, y, yaw, wheel angles
    q = bike.native.project(q, bike.p)
    return q, bike.native.dependent_speeds(q, u, bike.p)


@pytest.mark.parametrize("r,rc", [(0.3, 0.0), (0.3, 0.02), (0.35, 0.2), (0.3, 0.6)])
def test_contact_formula_is_the_lowest_point_of_the_torus(r, rc):
    """The oracle's own contact formula against a numerical search of the surface."""
    rng = np.random.default_rng(1)
    for _ in range(8):
        # wheel plane leaned up to 40 deg (the barrel's arc reaches 60 deg), any heading
        lean, heading = rng.uniform(-0.7, 0.7), rng.uniform(-np.pi, np.pi)
        axle = np.array([-np.sin(heading) * np.cos(lean), np.cos(heading) * np.cos(lean),
                         np.sin(lean)])
        centre = rng.normal(size=3)
        found = lowest_point_by_search(centre, axle, r, rc)
        # measured: height 4.4e-16, position 1e-10 (a flat maximum: ~sqrt(eps))
        assert abs(found[2] - tyre_contact(centre, axle, r, rc)[2]) < 4e-15
        assert np.abs(found - tyre_contact(centre, axle, r, rc)).max() < 1e-8


@pytest.mark.parametrize("crowns", CROWNS)
def test_upright_pitch_is_zero(crowns):
    """Meijaard's upright geometry: both tyres touch the ground at zero pitch."""
    bike, oracle = _bike(crowns)
    assert abs(oracle.pitch_on_ground(0.0, 0.0)) < 1e-15
    q, _ = bike.upright_state(3.0)
    assert np.abs(q).max() < 1e-15


@pytest.mark.parametrize("crowns", CROWNS)
@pytest.mark.parametrize("seed", [0, 1])
def test_contact_points_and_constraints_match_plain_geometry(crowns, seed):
    """At the model's projected state the oracle finds both contacts on the
    ground where the model says they are, and the model's dependent speeds
    roll both tyres without slip."""
    bike, oracle = _bike(crowns)
    q, u = _moving_state(bike, seed)
    pose = oracle.pose(q)
    points = bike.native.evaluate("contact_points", q, u, None, bike.p).reshape(2, 3)
    # measured: 0 and up to 4.4e-16 m
    assert np.abs(points[0] - pose["rear_contact"]).max() < 1e-14
    assert np.abs(points[1] - pose["front_contact"]).max() < 1e-14
    # the model projects to a Newton step below 1e-13: measured up to 8.5e-14
    assert np.abs(oracle.holonomic(q)).max() < 2e-13
    A = oracle.constraint_matrix(q)
    assert np.abs(A @ u).max() < 2e-15 * max(1.0, np.abs(u).max())  # measured 1.8e-16
    A_model = bike.native.evaluate("constraints", q, None, None, bike.p).reshape(6, 9)
    assert np.abs(A_model - A).max() < 5e-15  # measured 6.7e-16


@pytest.mark.parametrize("crowns", CROWNS)
def test_gravity_stiffness_from_the_potential_energy(crowns):
    """g K0 is the Hessian of the potential energy on the constraint manifold
    (pitch solved from the front contact height), in roll and steer."""
    bike, oracle = _bike(crowns)
    m = bike.linear_matrices()
    expected = oracle.gravity_stiffness()
    # measured 3e-10 .. 1.2e-9 relative (finite differences in the oracle)
    assert np.abs(m.g * m.K0 - expected).max() < 1e-8 * np.abs(expected).max()


@pytest.mark.parametrize("crowns", CROWNS[1:])
@pytest.mark.parametrize("seed", [2, 3])
def test_nonlinear_equations_match_lagrange(crowns, seed):
    """M, F, (dA/dt) u and the constrained accelerations and contact forces
    at a leaned, steered, moving state with torques applied."""
    bike, oracle = _bike(crowns)
    q, u = _moving_state(bike, seed)
    r = np.random.default_rng(seed).uniform(-2, 2, 3)
    M, F, A, c = oracle.equations(q, u, r)
    eom = bike.native.evaluate("eom", q, u, r, bike.p)
    # measured relative: M 4.5e-16, F 4e-10, (dA/dt) u 2e-10, u' 1.6e-9, lam 3.2e-10
    assert np.abs(eom[:81].reshape(9, 9) - M).max() < 4e-15 * np.abs(M).max()
    assert np.abs(eom[81:90] - F).max() < 4e-9 * np.abs(F).max()
    assert np.abs(eom[90:] - c).max() < 2e-9 * max(1.0, np.abs(c).max())
    udot, lam = bike.solve(q, u, r)
    ref_udot, ref_lam = oracle.accelerations(q, u, r, equations=(M, F, A, c))
    assert np.abs(udot - ref_udot).max() < 1.5e-8 * np.abs(ref_udot).max()
    assert np.abs(lam - ref_lam).max() < 3e-9 * np.abs(ref_lam).max()
