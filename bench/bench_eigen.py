"""Eigenvalues of the benchmark bicycle at 10,000 speeds: native closed-form
quartic versus numpy/LAPACK, in one process.

    .venv/bin/python -m bench.bench_eigen [--speeds N] [--repeat R]

Rows (best of R runs each, timeit):
  ours eigenvalues          bikemodels.whipple.stability.eigenvalues(..., vectors=False)
  ours + eigenvectors       ... vectors=True
  numpy eigvals (batched)   np.linalg.eigvals on the stacked (N, 4, 4) state
                            matrices, built beforehand (not timed)
  numpy eig (batched)       np.linalg.eig on the same stack
  numpy build + eigvals     building the stack plus eigvals
  per-speed loop, np eig    BicycleParameters style: for each speed build A
                            (np.linalg.solve) and call np.linalg.eig
Ratios are numpy's time over ours (eigenvalue rows against ours without
vectors, eig rows against ours with vectors). Matrices: Meijaard et al.
(2007) section 5.
"""
from __future__ import annotations

import argparse
import os
import platform
import timeit

import numpy as np

from bench.installed import require_installed_package

M = np.array([[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]])
C1 = np.array([[0.0, 33.86641391492494], [-0.85035641456978, 1.6854039739756]])
K0 = np.array([[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]])
K2 = np.array([[0.0, 76.59734589573222], [0.0, 2.65431523794604]])
G = 9.81


def stacked_state_matrices(speeds):
    """(N, 4, 4) with x = [phi, delta, phidot, deltadot], vectorised numpy."""
    Minv = np.linalg.inv(M)
    A = np.zeros((speeds.size, 4, 4))
    A[:, 0, 2] = A[:, 1, 3] = 1.0
    A[:, 2:, :2] = -(G * (Minv @ K0))[None] - (speeds ** 2)[:, None, None] * (Minv @ K2)[None]
    A[:, 2:, 2:] = -speeds[:, None, None] * (Minv @ C1)[None]
    return A


def per_speed_loop(speeds):
    """What BicycleParameters' Bicycle.eig does: one state matrix and one
    np.linalg.eig per speed, in Python."""
    n = speeds.size
    evals = np.zeros((n, 4), dtype=complex)
    evecs = np.zeros((n, 4, 4), dtype=complex)
    for i, v in enumerate(speeds):
        A = np.zeros((4, 4))
        A[0, 2] = A[1, 3] = 1.0
        A[2:, :2] = -np.linalg.solve(M, G * K0 + v ** 2 * K2)
        A[2:, 2:] = -np.linalg.solve(M, v * C1)
        evals[i], evecs[i] = np.linalg.eig(A)
    return evals, evecs


def best_ms(fn, repeat, number=1):
    return 1e3 * min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=int, default=10_000)
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args(argv)
    require_installed_package()
    # imported after the check, so a missing build is named with its cure
    from bikemodels.whipple import stability

    speeds = np.linspace(0.0, 10.0, args.speeds)
    A = stacked_state_matrices(speeds)

    # agreement first: a fast wrong answer is not a result
    ours = stability.eigenvalues(M, C1, K0, K2, G, speeds)
    ref = np.linalg.eigvals(A)
    err = max(np.abs(np.sort_complex(o) - np.sort_complex(r)).max() / np.abs(r).max()
              for o, r in zip(ours, ref))

    rows = {}
    rows["ours eigenvalues"] = best_ms(lambda: stability.eigenvalues(M, C1, K0, K2, G, speeds),
                                       args.repeat)
    rows["ours + eigenvectors"] = best_ms(
        lambda: stability.eigenvalues(M, C1, K0, K2, G, speeds, vectors=True), args.repeat)
    rows["numpy eigvals (batched)"] = best_ms(lambda: np.linalg.eigvals(A), args.repeat)
    rows["numpy eig (batched)"] = best_ms(lambda: np.linalg.eig(A), args.repeat)
    rows["numpy build + eigvals"] = best_ms(
        lambda: np.linalg.eigvals(stacked_state_matrices(speeds)), args.repeat)
    rows["per-speed loop, np eig"] = best_ms(lambda: per_speed_loop(speeds), max(3, args.repeat // 5))

    base = {"ours eigenvalues": "ours eigenvalues", "ours + eigenvectors": "ours + eigenvectors",
            "numpy eigvals (batched)": "ours eigenvalues", "numpy eig (batched)": "ours + eigenvectors",
            "numpy build + eigvals": "ours eigenvalues", "per-speed loop, np eig": "ours + eigenvectors"}
    print(f"bikemodels eigen benchmark: {args.speeds} speeds, best of {args.repeat}")
    print(f"python {platform.python_version()}, numpy {np.__version__}, "
          f"{platform.machine()}, {os.cpu_count()} cpus")
    print(f"max relative difference ours vs numpy eigvals: {err:.2e}")
    print(f"{'':26s} {'ms':>9s} {'us/speed':>9s} {'x ours':>8s}")
    for name, ms in rows.items():
        ratio = ms / rows[base[name]]
        print(f"{name:26s} {ms:9.3f} {1e3 * ms / args.speeds:9.3f} {ratio:8.1f}")
    r1 = rows["numpy eigvals (batched)"] / rows["ours eigenvalues"]
    r2 = rows["per-speed loop, np eig"] / rows["ours + eigenvectors"]
    r3 = rows["per-speed loop, np eig"] / rows["ours eigenvalues"]
    print(f"\nnumpy batched eigvals / ours: {r1:.1f}x (target >= 5x)")
    print(f"per-speed np.linalg.eig loop / ours with vectors: {r2:.0f}x, "
          f"/ ours values only: {r3:.0f}x (target >= 50x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
