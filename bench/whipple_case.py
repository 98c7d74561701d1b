"""The benchmark bicycle (crowned Whipple model) and its states, shared by the
Whipple benchmarks so every table measures the same state."""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from bikemodels.whipple import Whipple


@dataclass
class Case:
    bike: Whipple
    q: np.ndarray  # full consistent coordinates
    u: np.ndarray  # full consistent speeds
    y: np.ndarray  # reduced state
    r: np.ndarray  # inputs (zero)


def make_case(speed=5.0, roll=0.05, roll_rate=0.3) -> Case:
    # imported here, after the script's main() has checked the package is installed
    from bikemodels.whipple import Whipple

    bike = Whipple().with_crowns(rear=0.3, front=0.05)
    q, u = bike.upright_state(speed, roll=roll, roll_rate=roll_rate)
    r = np.zeros(bike.native.manifest["sizes"]["n_r"])
    return Case(bike, q, u, bike.reduced_state(q, u), r)


def random_states(case: Case, count: int, seed: int = 1) -> np.ndarray:
    """Reduced states scattered around the benchmark state (moderate lean, steer, rates)."""
    rng = np.random.default_rng(seed)
    Y = np.repeat(case.y[None, :], count, axis=0)
    names = case.bike.state_names
    spread = {"x": 10.0, "y": 10.0, "yaw": np.pi, "roll": 0.15, "theta_R": np.pi,
              "steer": 0.15, "theta_F": np.pi, "u_roll": 0.5, "u_theta_R": 2.0, "u_steer": 1.0}
    for k, name in enumerate(names):
        Y[:, k] += spread[name] * rng.uniform(-1.0, 1.0, count)
    return Y
