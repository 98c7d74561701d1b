"""
The child's roller bike
=======================

How the crowned rear roller of a child's balance bike moves its low-speed
modes: the roller's profile (crown radius), its inertia (mass, spin
inertia) and the axle height relative to the centre of mass
(``src/bikemodels/whipple/data/child_balance_bike_roller.toml``; the study
of :doc:`/guide/roller`). Speeds 0–8 m/s; a child glides at about
1.5–3 m/s.

Run from the checkout root; the figures go into the folder given as the
argument (else a new temporary folder, printed)::

    .venv/bin/python examples/roller_study.py out/
"""
import sys
import tempfile
from importlib import resources
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from bikemodels.figures import save_figure
from bikemodels.whipple import Whipple, load_parameters, stability
from bikemodels.whipple.optimize import optimize
from bikemodels.whipple.plotting import plot_eigenvalues
from bikemodels.whipple.sweep import sweep
from bikemodels.whipple.sweep_plot import plot_sweep

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="roller_study-"))
SPEEDS = np.linspace(0.0, 8.0, 801)
CHILD_SPEEDS = (1.5, 3.0)  # m/s: a child gliding on a balance bike (walking to running pace)


def base_parameters():
    path = resources.files("bikemodels.whipple").joinpath("data/child_balance_bike_roller.toml")
    return load_parameters(str(path))


def variations(base):
    axle = lambda h: f"axle height rR = {h:g} m ({-base.zB - h:.2f} m below the COM)"  # noqa: E731
    return [
        ("profile", [(f"roller crown radius rcR = {rc:g} m", base.replace(rcR=rc))
                     for rc in (0.0, 0.05, 0.1, 0.2, 0.5, 1.0)]),
        ("inertia", [(f"roller spin inertia IRyy = {i:g} kg m²", base.replace(IRyy=i))
                     for i in (0.001, 0.005, 0.007)]
         + [(f"roller mass mR = {m:g} kg", base.replace(mR=m)) for m in (0.5, 3.0)]),
        ("axle height", [(axle(h), base.replace(rR=h)) for h in (0.06, 0.10, 0.15)]
         + [(f"rider COM zB = {z:g} m (axle {-z - base.rR:.2f} m below it)", base.replace(zB=z))
            for z in (-0.40, -0.60)]),
    ]


def table(groups):
    """The weave and capsize speeds of every variation, as a Markdown table."""
    fmt = lambda x: "none" if x is None else f"{x:.2f}"  # noqa: E731
    lines = ["| variation of the base roller bike | weave speed [m/s] | capsize speed [m/s] "
             "| self-stable [m/s] | " + " | ".join(f"max Re at {v:g} m/s [1/s]" for v in CHILD_SPEEDS)
             + " |", "|---" * (4 + len(CHILD_SPEEDS)) + "|"]
    for _, rows in groups:
        for label, params in rows:
            m = Whipple(params).linear_matrices()
            r = stability.analyse(m.M, m.C1, m.K0, m.K2, m.g, SPEEDS)
            ranges = "; ".join(f"{lo:.2f}–{hi:.2f}" + ("+" if hi >= SPEEDS[-1] else "")
                               for lo, hi in r.stable_ranges) or "none"
            ev = stability.eigenvalues(m.M, m.C1, m.K0, m.K2, m.g, np.array(CHILD_SPEEDS))
            re = " | ".join(f"{x:.2f}" for x in ev.real.max(axis=1))
            lines.append(f"| {label} | {fmt(r.weave_speed)} | {fmt(r.capsize_speed)} | {ranges} | {re} |")
    return "\n".join(lines)


def plot_modes(groups, path):
    """Largest real part against speed, one panel per studied quantity."""
    fig = Figure(figsize=(4.3 * len(groups), 3.6), constrained_layout=True)
    axs = fig.subplots(1, len(groups), sharey=True)
    for ax, (title, rows) in zip(axs, groups):
        for label, params in rows:
            m = Whipple(params).linear_matrices()
            ev = stability.eigenvalues(m.M, m.C1, m.K0, m.K2, m.g, SPEEDS)
            ax.plot(SPEEDS, ev.real.max(axis=1), label=label.split(" (")[0], lw=1.2)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.axvspan(*CHILD_SPEEDS, color="0.9", zorder=0)
        ax.set_title(f"roller {title}", fontsize=10)
        ax.set_xlabel("speed [m/s]")
        ax.set_ylim(-3, 6)
        ax.legend(fontsize=6.5)
    axs[0].set_ylabel("largest real part [1/s] (< 0: self-stable)")
    return save_figure(fig, path, dpi=100)


# %%
# The variations
# --------------
# Each quantity varied alone from the base bike: the weave and capsize
# speeds (Meijaard et al. 2007), the self-stable speed range and the
# largest real part of the eigenvalues at a child's gliding speeds.
base = base_parameters()
groups = variations(base)
print(table(groups))
print(f"\nfigures in {OUT}")

# %%
# The largest real part against speed, one panel per quantity (grey: a
# child's gliding speeds).
modes_png = plot_modes(groups, OUT / "roller_modes.png")

# %%
# A sweep: crown radius × axle height
# -----------------------------------
# 41 × 19 designs, each at 161 speeds (:func:`bikemodels.whipple.sweep.sweep`).
res = sweep({"rcR": np.linspace(0.0, 1.0, 41), "rR": np.linspace(0.06, 0.15, 19)},
            np.linspace(0.0, 8.0, 161), base)
sweep_png = plot_sweep(res, OUT / "roller_sweep.png",
                       title="child roller bike: roller crown radius x axle height (speeds 0-8 m/s)")

# %%
# Optimising the roller
# ---------------------
# All four roller quantities in a box (IPOPT through CasADi,
# :func:`bikemodels.whipple.optimize.optimize`), for three objectives.
box = {"rcR": (0.02, 1.0), "mR": (0.5, 3.0), "IRyy": (0.001, 0.007), "rR": (0.06, 0.15)}
for objective, cons in (("min-weave-speed", ["capsize_speed>=5"]),
                        ("max-stable-range:8", []), ("max-margin:1.5:3", [])):
    opt = optimize(objective, box, cons, base)
    active = ", ".join(f"{k} ({v['multiplier']:+.3g})" for k, v in opt.multipliers.items())
    print(f"{objective} {cons}: {opt.status}; objective {opt.objective:.4f}; "
          + ", ".join(f"{k} = {v:.4g}" for k, v in opt.optimum.items())
          + f"; weave {opt.weave_speed}, capsize {opt.capsize_speed}; active: {active}; "
          f"iterations {[s.iterations for s in opt.starts]}\n")
    if objective == "min-weave-speed":
        lowest_weave = opt

# %%
# The box treats IRyy, mR and rR as independent, but a roller of mass mR
# and radius rR has IRyy ≤ mR rR²: at the optimum's mR = 0.5 kg,
# rR = 0.06 m that is 0.0018 kg m², the buildable optimum.
real = optimize("min-weave-speed", {**box, "IRyy": (0.001, 0.0018)}, ["capsize_speed>=5"], base)
print(f"with IRyy <= 0.0018 kg m^2 (buildable): {real.status}; weave "
      f"{real.weave_speed:.4f} m/s; " + ", ".join(f"{k} = {v:.4g}" for k, v in real.optimum.items()))

# %%
# The eigenvalues of the bike with the lowest weave speed.
optimum_png = plot_eigenvalues(lowest_weave.stability, OUT / "roller_optimum_eigenvalues.png",
                               title="roller bike: lowest weave speed, capsize speed >= 5 m/s")
