"""Recovery maps of the benchmark bicycle and the child's roller bike
(docs/guide/recovery.md): the figures and the Markdown table.

    PYTHONPATH=. .venv/bin/python docs/recovery_study.py   # writes docs/recovery_*.png, prints Markdown

How large a roll-rate kick each recovers from without a rider, over speed,
for several rear crown radii (the roller's profile for the child's bike).
"""
import time
from importlib import resources
from pathlib import Path

import numpy as np

from bikemodels.whipple import WhippleParameters, load_parameters, recovery
from bikemodels.whipple.recovery_plot import plot_recovery

HERE = Path(__file__).resolve().parent
STUDIES = {
    # name: (parameters, rear crown radii [m], speeds [m/s], largest kick [rad/s])
    "benchmark": (WhippleParameters.benchmark, [0.0, 0.1, 0.3, 0.5], np.arange(3.0, 10.01, 0.25),
                  8.0),
    "roller": (lambda: load_parameters(str(resources.files("bikemodels.whipple").joinpath(
        "data/child_balance_bike_roller.toml"))), [0.1, 0.2, 0.5, 1.0],
        np.arange(2.0, 10.01, 0.25), 12.0),
}
TITLES = {"benchmark": "Meijaard 2007 benchmark", "roller": "child's roller bike"}


def summary(name, result):
    lines = []
    for (rear, _), rows in result.frame.groupby(["rear_crown", "front_crown"], sort=False):
        ranges = "; ".join(f"{lo:.2f}–{hi:.2f}" + ("+" if hi >= rows.speed.max() else "")
                           for lo, hi in result.stable_ranges[(rear, _)]) or "none"
        best = rows.loc[rows.recovered.idxmax()]
        wide = rows.speed[rows.recovered >= 1.0]
        wide = f"{wide.min():.2f}–{wide.max():.2f}" if len(wide) else "none"
        gaps = rows.speed[rows.gaps_positive | rows.gaps_negative]
        gaps = ", ".join(f"{v:g}" for v in gaps) or "none"
        lines.append(f"| {TITLES[name]} | {rear:g} | {ranges} | {best.recovered:.2f} at "
                     f"{best.speed:g} | {wide} | {gaps} |")
    return lines


def main():
    out = ["| bicycle | rear crown [m] | linear self-stable [m/s] | largest kick recovered "
           "[rad/s] at [m/s] | recovers ≥ 1 rad/s at [m/s] | gaps at [m/s] |",
           "|---|---|---|---|---|---|"]
    for name, (parameters, crowns, speeds, max_kick) in STUDIES.items():
        start = time.perf_counter()
        result = recovery("roll-rate", speeds, parameters(), rear_crowns=crowns,
                          max_kick=max_kick)
        plot_recovery(result, HERE / f"recovery_{name}.png", title=TITLES[name])
        print(f"{name}: {result.simulations} simulations in {time.perf_counter() - start:.0f} s "
              f"({result.where})")
        out += summary(name, result)
    print("\n".join(out))


if __name__ == "__main__":
    main()
