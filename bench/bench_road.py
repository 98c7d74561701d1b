"""The braking model's right-hand side with and without a road profile.

The same reduced states (a slow roll over a 2 cm cosine bump, 3 m long) are
evaluated by the native state derivative of three models of the test
rider, side by side in one process (best of interleaved repeats): no
profile (the lookups read 0), a flat all-zero profile (the tables are
interpolated, giving 0) and the bump. The difference is the cost of the two
table lookups per evaluation (lookup_arguments plus two Hermite pieces
found by bisection). The zero profile is checked to give bit-identical
derivatives.

    .venv/bin/python -m bench.bench_road
"""
from __future__ import annotations

import numpy as np

from bench.installed import require_installed_package
from bench.machine import banner
from bench.tables import ratio
from bench.timing import interleaved_best


def main():
    require_installed_package()
    # imported after the check, so a missing build is named with its cure
    from bikemodels import braking

    banner("bench_road: braking right-hand side, no road profile vs a flat one vs a bump")
    bump = braking.bump(0.02, 3.0, 2.0)
    models = {
        "no profile": braking.BrakingModel.for_rider("test_rider"),
        "zero profile (2 points)": braking.BrakingModel.for_rider(
            "test_rider", road=braking.RoadProfile.from_points([-5.0, 50.0], [0.0, 0.0])),
        "bump (65 points)": braking.BrakingModel.for_rider("test_rider", road=bump),
    }
    ref = models["bump (65 points)"]
    series = braking.PressureSeries(np.array([0.0, 2.0]), np.zeros(2), name="coast")
    res = braking.run(ref, braking.Manoeuvre(3.0, series))
    rows, q0 = res.states, res.equilibrium.q
    r = np.zeros((len(rows), 3))
    print(f"{len(rows)} states of a 2.2 s roll at 3 m/s over the bump; "
          f"run: {res.stats['steps']} CVODE steps, {res.stats['rhs_evaluations']} right-hand sides")
    out = {name: m.native.state_derivative(rows, m.p, r, q0, chain=True)[0]
           for name, m in models.items()}
    same = np.array_equal(out["no profile"], out["zero profile (2 points)"])
    print(f"zero profile bit-identical to no profile: {same}")
    cases = {name: (lambda m=m: m.native.state_derivative(rows, m.p, r, q0, chain=True))
             for name, m in models.items()}
    best = interleaved_best(cases, repeat=7, target=0.2)
    base = best["no profile"]
    print(f"{'case':28s} {'us per right-hand side':>24s} {'vs no profile':>14s}")
    for name, seconds in best.items():
        print(f"{name:28s} {1e6 * seconds / len(rows):24.2f} {ratio(seconds, base):>14s}")


if __name__ == "__main__":
    main()
