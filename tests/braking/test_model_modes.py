"""Where the bike-and-rider oscillation after a brake step comes from.

The linearised model (finite differences of the native state derivative at
the static equilibrium) against an independent hand formula: the bicycle
(rear hub x, z, pitch, fork travel) on its tyres and fork, with the passive
rider frozen in space (his modes sit at 2-4 Hz, far below) so that the
seat, leg and arm springs act towards a fixed point. Hands and feet ride
with the bicycle (loop closures), forearms and shanks half with it.
Without dampers the model's bounce mode (14.7 Hz) and fork mode (40.3 Hz)
are the hand formula's 15.3 and 41.0 Hz; the damped model rings at 14 Hz
(tests/braking/test_manoeuvre.py) because the fork damper (4 kN s/m, c w = 350 kN/m
against k = 25 kN/m at 14 Hz) nearly locks the fork: the bicycle then bounces
and pitches on its 200 kN/m tyres under a decoupled rider. The paper's
~10 Hz lies between this and a rigid rider (8 Hz with 100 x stiffer rider
springs): the gap is the rider's coupling, not a missing mass. The 14 Hz
is a documented deviation from the paper (tests/data/published/braking.md,
validation table); no test forbids a mode nearer 10 Hz.
"""
import numpy as np
import pytest

from bikemodels.braking import BrakingModel, assemble
from tests.oracles.braking_linear import state_jacobian


def _linear_modes(model):
    eq = model.static_equilibrium()
    lam = np.linalg.eigvals(state_jacobian(model, model.reduced(eq.q, eq.u), eq.q))
    return eq, np.sort(np.abs(lam[lam.imag > 1e-6])) / (2 * np.pi)


def _bike_on_frozen_rider(model, eq):
    """Undamped frequencies [Hz] of the bicycle's [x, z, pitch, fork] (small motions)."""
    v, i = model._pv, model.index
    th = eq.q[i("pitch")]
    rot = np.array([[np.cos(th), np.sin(th)], [-np.sin(th), np.cos(th)]])
    origin = np.array([eq.q[i("x")], eq.q[i("z")]])
    pts = model.native.evaluate("rider_points", q=eq.q, u=eq.u, p=model.p).reshape(11, 2)
    P = dict(zip(("seat", "hip", "lumbar", "shoulder", "elbow", "wrist", "grip", "knee",
                  "ankle", "ball", "head"), pts))

    def local(world):  # road frame -> frame axes from the rear hub
        return rot.T @ (np.asarray(world) - origin)

    def jac(p):  # small displacement (road x, z) of a frame-fixed point p
        return np.array([[1.0, 0.0, p[1], 0.0], [0.0, 1.0, -p[0], 0.0]])

    axis = np.array([v["D_x"] - v["C_x"], v["D_z"] - v["C_z"]])
    axis /= np.linalg.norm(axis)
    hub_f = np.array([v["F_x"], v["F_z"]]) + eq.q[i("fork")] * axis
    bodies = [(v["m_frame"], (v["frame_cx"], v["frame_cz"]), v["I_frame"]),
              (v["m_das"], (v["das_x"], v["das_z"]), v["I_das"]),
              (v["m_saddle"], (v["G_x"], v["G_z"]), 0.0),
              (v["m_stanchion"], (v["stanchion_cx"], v["stanchion_cz"]), v["I_stanchion"]),
              (v["m_handlebar"], (v["H_x"], v["H_z"]), 0.0),
              (v["m_wheel_R"], (0.0, 0.0), 0.0),
              (v["m_hand"], local(P["grip"]), v["I_hand"]),
              (v["m_foot"], local(P["ball"]), v["I_foot"]),
              (v["m_lower_arm"] / 2, local(P["wrist"]), 0.0),
              (v["m_shank"] / 2, local(P["ankle"]), 0.0)]
    M, K = np.zeros((4, 4)), np.zeros((4, 4))
    for m, p, inertia in bodies:
        M += m * jac(p).T @ jac(p)
        M[2, 2] += inertia
    j_hub = jac(hub_f)
    j_hub[:, 3] = axis
    M += (v["m_dip"] + v["m_wheel_F"]) * j_hub.T @ j_hub
    M[2, 2] += v["I_dip"]
    rolling = [v["R0"] - d for d in eq.tyre_deflections]
    M[0, 0] += v["I_wheel_R"] / rolling[0] ** 2 + v["I_wheel_F"] / rolling[1] ** 2

    def spring(k, j, e):
        g = np.asarray(e) @ j
        return k * np.outer(g, g)

    up, ahead = (0.0, 1.0), (1.0, 0.0)
    K += spring(v["k_tyre"], jac((0.0, 0.0)), up) + spring(v["k_tyre"], j_hub, up)
    K[3, 3] += v["k_fork"]
    seat = local(P["seat"])
    K += spring(v["k_seat"], jac(seat), up) + spring(v["k_seat_x"], jac(seat), ahead)
    for k, rider_end, bike_end in ((v["k_leg"], "hip", "ankle"), (v["k_arm"], "shoulder", "wrist")):
        e = P[bike_end] - P[rider_end]
        K += spring(k, jac(local(P[bike_end])), e / np.linalg.norm(e))
    w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return np.sort(np.sqrt(np.abs(w2))) / (2 * np.pi)


@pytest.fixture(scope="module")
def undamped():
    params = assemble("test_rider", grip="good")
    off = {k: 0.0 for k in params.values if k.startswith("c_") and k != "c_stop"}
    model = BrakingModel(params.with_values(**off))
    eq, freqs = _linear_modes(model)
    return model, eq, freqs, _bike_on_frozen_rider(model, eq)


def test_bounce_mode_is_the_bicycle_on_its_tyres_under_a_frozen_rider(undamped):
    _, _, freqs, hand = undamped
    bounce = hand[2]  # [x, pitch-with-fork, bounce, fork]: 1.8, 8.1, 15.3, 41.0 Hz
    nearest = freqs[np.argmin(np.abs(freqs - bounce))]
    # measured 14.71 Hz (model) vs 15.31 Hz (hand formula): -3.9 %
    assert nearest == pytest.approx(bounce, rel=0.06)


def test_fork_mode_is_the_unsprung_mass_between_fork_and_tyre(undamped):
    _, _, freqs, hand = undamped
    fork = hand[3]
    nearest = freqs[np.argmin(np.abs(freqs - fork))]
    assert nearest == pytest.approx(fork, rel=0.03)  # measured 40.25 vs 40.99 Hz: -1.8 %
