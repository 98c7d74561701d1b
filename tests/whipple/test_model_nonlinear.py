"""Nonlinear Whipple bicycle: invariants, the linear limit, and the generated C."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, curve_fit

from bikemodels._native.whipple_toroidal import NativeModelError
from bikemodels.whipple import Whipple

from tests.oracles.gil_probe import holds_the_gil, longest_stall
from tests.oracles.whipple_oracle import Bicycle

CROWNED = {"rear": 0.3, "front": 0.05}
# Relative energy drift over the runs below: measured 2.5e-14 .. 1.2e-13
# (rtol 1e-11 .. 1e-12); a wrong integrator coefficient raised it to 3e-9.
ENERGY_DRIFT = 1e-12


@pytest.fixture(scope="module")
def crowned_run():
    bike = Whipple().with_crowns(**CROWNED)
    sim = bike.simulate(5.0, speed=4.0, roll=0.05, steer=-0.02, roll_rate=0.3,
                        rtol=1e-12, atol=1e-13)
    return bike, sim


def test_energy_is_conserved(crowned_run):
    _, sim = crowned_run
    energy = sim.energy()
    assert np.abs(energy - energy[0]).max() / abs(energy[0]) < ENERGY_DRIFT


def test_energy_is_conserved_on_knife_edges():
    sim = Whipple().simulate(5.0, speed=5.0, roll=0.05, roll_rate=0.3, rtol=1e-12, atol=1e-13)
    energy = sim.energy()
    assert np.abs(energy - energy[0]).max() / abs(energy[0]) < ENERGY_DRIFT


def test_simulated_states_satisfy_the_independent_constraints(crowned_run):
    """The states a Simulation rebuilds are projected by the model itself, so
    its own residuals vanish by construction; the independent geometry of
    whipple_oracle.py must find both tyres on the ground and rolling too
    (measured: 3.7e-15 m, 2.9e-15 m/s)."""
    bike, sim = crowned_run
    oracle = Bicycle(bike.parameters.to_dict())
    for i in range(0, len(sim.t), 50):
        assert np.abs(oracle.holonomic(sim.q[i])).max() < 2e-13
        assert np.abs(oracle.constraint_matrix(sim.q[i]) @ sim.u[i]).max() < 3e-14


def _vertical_momentum(oracle, q, u):
    """Total vertical momentum sum m_i dz_i/dt [kg m/s], from the oracle's kinematics."""
    return sum(m * (oracle.jacobian(lambda qq, i=i: oracle.pose(qq)["positions"][i][2], q) @ u)
               for i, m in enumerate(oracle.masses))


def test_contact_forces_change_the_vertical_momentum(crowned_run):
    """Newton vertically: the integral of (normal loads - weight) over the run
    is the change of the total vertical momentum (z down: the ground pushes
    up). Measured: 4.4e-11 of the weight impulse (Simpson's rule on 10 ms);
    the mean load itself is 1.7e-4 off the weight."""
    from scipy.integrate import simpson

    bike, sim = crowned_run
    p = bike.parameters
    oracle = Bicycle(p.to_dict())
    forces = sim.to_dataframe()
    assert (forces.rear_normal > 0).all() and (forces.front_normal > 0).all()
    weight = oracle.masses.sum() * p.g
    impulse = simpson(weight - forces.rear_normal - forces.front_normal, x=sim.t)
    change = _vertical_momentum(oracle, sim.q[-1], sim.u[-1]) - _vertical_momentum(
        oracle, sim.q[0], sim.u[0])
    assert abs(impulse - change) < 5e-10 * weight * sim.t[-1]
    # and the loads do vary: the impulse is not trivially zero
    assert np.ptp(forces.rear_normal + forces.front_normal) > 1e-3 * weight


def _damped_cosine(t, a, sigma, omega, phase):
    return a * np.exp(sigma * t) * np.cos(omega * t + phase)


@pytest.mark.parametrize("crowns", [(0.0, 0.0), (0.3, 0.0)])
def test_small_weave_matches_linear_eigenvalue(crowns):
    """A small weave-shaped perturbation at 5 m/s grows/decays at the weave eigenvalue."""
    speed = 5.0
    bike = Whipple().with_crowns(rear=crowns[0], front=crowns[1])
    A = bike.linear_matrices().state_matrix(speed)
    values, vectors = np.linalg.eig(A)
    k = np.argmax(values.imag)  # the weave: the oscillatory pair
    weave = values[k]
    start = 1e-4 * np.real(vectors[:, k] / vectors[0, k])  # roll amplitude 1e-4 rad
    q0, u0 = bike.upright_state(speed, roll=start[0], steer=start[1],
                                roll_rate=start[2], steer_rate=start[3])
    f = bike.ode_function(q_guess=q0)
    roll_index = bike.state_names.index("roll")
    sol = solve_ivp(f, (0.0, 4.0), bike.reduced_state(q0, u0), method="DOP853",
                    rtol=1e-12, atol=1e-16, dense_output=True)
    roll = lambda t: sol.sol(t)[roll_index]
    # Frequency from zero crossings (independent of the fit).
    grid = np.linspace(0.05, 4.0, 4000)
    sign = np.sign(roll(grid))
    crossings = [brentq(roll, grid[i], grid[i + 1]) for i in np.nonzero(sign[:-1] != sign[1:])[0]]
    omega = np.pi / np.mean(np.diff(crossings))
    t = np.linspace(0.0, 4.0, 2000)
    (a, sigma, omega_fit, phase), _ = curve_fit(_damped_cosine, t, roll(t),
                                                p0=[1e-4, 0.0, omega, 0.0])
    # measured: frequencies 1e-8 relative, decay rate 4e-8 (knife edge) and
    # 9e-7 (rear crown 0.3 m), the 1e-4 rad amplitude's nonlinear share
    assert omega == pytest.approx(weave.imag, rel=1e-7)
    assert omega_fit == pytest.approx(weave.imag, rel=1e-7)
    assert sigma == pytest.approx(weave.real, rel=1e-5)


def test_accelerations_batch_equals_single_calls(crowned_run):
    bike, sim = crowned_run
    batch, lam = bike.native.accelerations(sim.q[:5], sim.u[:5], bike.p)
    for i in range(5):
        single, single_lam = bike.solve(sim.q[i], sim.u[i])
        assert np.array_equal(batch[i], single) and np.array_equal(lam[i], single_lam)


def test_bad_state_gives_clear_errors():
    bike = Whipple()
    q, u = bike.upright_state(5.0)
    with pytest.raises(ValueError, match="q must have shape"):
        bike.accelerations(q[:5], u)
    q_bad = q.copy()
    q_bad[4] = np.nan
    with pytest.raises(NativeModelError, match="NaN"):
        bike.native.project(q_bad, bike.p)
    f = bike.ode_function(q_guess=q)
    y = bike.reduced_state(q, u)
    y[0] = np.inf
    with pytest.raises(NativeModelError, match="right-hand side"):
        f(0.0, y)
    with pytest.raises(ValueError, match="duration"):
        bike.simulate(-1.0)


def test_wheel_plane_horizontal_is_reported_not_nan():
    """Lying flat (roll = 90 deg) the toroidal contact is undefined: an error, not NaN."""
    bike = Whipple().with_crowns(front=0.05)
    q, _ = bike.upright_state(1.0)
    q[4] = np.pi / 2
    with pytest.raises(NativeModelError):
        bike.native.project(q, bike.p)


def test_native_integrator_matches_scipy_at_tight_tolerance():
    """The compiled Dormand-Prince 5(4) agrees with scipy's DOP853 (a different method)."""
    bike = Whipple().with_crowns(**CROWNED)
    t = np.linspace(0.0, 3.0, 61)
    native = bike.simulate(3.0, speed=5.0, roll=0.05, roll_rate=0.3, t_eval=t, rtol=1e-11,
                           atol=1e-13)
    scipy_run = bike.simulate(3.0, speed=5.0, roll=0.05, roll_rate=0.3, t_eval=t,
                              method="DOP853", rtol=1e-13, atol=1e-14)
    assert np.abs(native.y - scipy_run.y).max() < 3e-11  # measured 2.8e-12
    energy = native.energy()
    assert np.abs(energy - energy[0]).max() / abs(energy[0]) < ENERGY_DRIFT


def test_native_integrator_rejects_bad_requests():
    bike = Whipple()
    q, u = bike.upright_state(5.0)
    y = bike.reduced_state(q, u)
    with pytest.raises(ValueError, match="strictly increasing"):
        bike.native.integrate(y, [0.0, 1.0, 0.5], bike.p, q_guess=q)
    with pytest.raises(ValueError, match="rtol"):
        bike.native.integrate(y, [0.0, 1.0], bike.p, q_guess=q, rtol=0.0)
    with pytest.raises(NativeModelError, match="maximum number of steps"):
        bike.native.integrate(y, [0.0, 1.0], bike.p, q_guess=q, max_steps=3)


def test_threaded_batch_equals_serial(crowned_run):
    """Splitting a batch over threads changes neither values nor row order."""
    bike, sim = crowned_run
    serial = bike.native.state_derivative(sim.y, bike.p, q_guess=sim.q[0])
    threaded = bike.native.state_derivative(sim.y, bike.p, q_guess=sim.q[0], threads=2)
    assert all(np.array_equal(a, b) for a, b in zip(serial, threaded))


def test_native_batch_releases_the_gil():
    """While one thread runs a long native batch, Python runs in another.

    Measured on 2 shared cores: the batch takes 0.4-0.6 s, the longest stall
    of the other thread 0.02 s; the GIL-holding control stalls it for 0.27
    of its 0.30 s.
    """
    bike = Whipple().with_crowns(**CROWNED)
    q0, u0 = bike.upright_state(5.0, roll=0.05)
    y = np.repeat(bike.reduced_state(q0, u0)[None, :], 100_000, axis=0)
    duration, stall = longest_stall(lambda: bike.native.state_derivative(y, bike.p, q_guess=q0))
    assert duration > 0.1, duration  # long enough to tell
    assert stall < 0.5 * duration, (stall, duration)
    duration, stall = longest_stall(holds_the_gil)  # the probe does see a held GIL
    assert stall > 0.5 * duration, (stall, duration)


def test_barrel_roller_wider_than_the_wheel_is_well_posed():
    """A child's-bike roller (crown radius twice the wheel radius) runs and conserves energy."""
    bike = Whipple().with_crowns(rear=0.6)  # rR = 0.3 m
    sim = bike.simulate(2.0, speed=4.0, roll=0.02, roll_rate=0.1, rtol=1e-12, atol=1e-13)
    energy = sim.energy()
    assert np.abs(energy - energy[0]).max() / abs(energy[0]) < ENERGY_DRIFT
    oracle = Bicycle(bike.parameters.to_dict())
    assert max(np.abs(oracle.holonomic(q)).max() for q in sim.q[::20]) < 2e-13


def test_a_slow_fall_that_turns_singular_ends_with_a_termination():
    """At 0.2 m/s the bicycle falls over; the equations turn singular on the way
    down. simulate ends there with a 'solver stopped' termination and every
    row reconstructed (each from its own coordinates), not an exception."""
    run = Whipple().simulate(40, speed=0.2, roll_rate=0.2, rtol=1e-8, atol=1e-10)
    assert run.termination is not None and run.termination.event.startswith("solver stopped")
    assert run.t[-1] <= run.termination.time < 40
    assert np.isfinite(run.q).all() and np.isfinite(run.lam).all()
    assert np.abs(run.constraint_residuals()).max() < 1e-9
