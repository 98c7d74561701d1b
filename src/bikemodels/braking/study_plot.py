"""Figures of a braking study (``bikemodels brake-study --plot``).

- Named riders: the braking envelope, one panel per rider (and speed):
  pressure rise rate x grip (x speed when one grip is studied at several
  speeds), each run a dot coloured by its outcome, with contours of the
  stopping distance.
- Sampled riders (``sample:N``): the fraction of them that nose over
  against the pressure rise rate, one panel per grip, one line per speed.

Both need trapezoid inputs at two rise rates or more (the x axis); runs
that failed are left out and counted in the title.
"""
from __future__ import annotations

import numpy as np

from ..errors import BikemodelsError
from ..figures import check_figure_path, save_figure
from ..tyre.grip_surfaces import GRIP_SURFACES
from .studies import OUTCOMES, pressure_rate

COLOURS = dict(zip(OUTCOMES, ["tab:red", "tab:orange", "tab:purple", "tab:blue", "tab:green",
                              "tab:gray"]))
MAX_PANELS = 36


def check_plot_inputs(path, pressure_specs) -> None:
    """Refuse a plot that cannot be drawn, before anything runs.

    Parameters
    ----------
    path : str or os.PathLike
        The figure file asked for.
    pressure_specs : iterable
        The study's pressure inputs (spec strings or series); the figure needs
        trapezoids at two rise rates or more.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        For an unusable path or format, or fewer than two trapezoid rise rates.
    """
    check_figure_path(path)
    rates = {pressure_rate(s) for s in pressure_specs if isinstance(s, str)}
    if len({r for r in rates if np.isfinite(r)}) < 2:
        raise BikemodelsError("--plot needs trapezoid inputs at two rise rates or more "
                              "(e.g. --pressure trapezoid:300..1500/13,100,1.0)")


def plot_study(result, path):
    """Write the figure of a braking study: the envelope (named riders) or the
    nose-over fraction (sampled riders) against the pressure rise rate [bar/s].

    Parameters
    ----------
    result : StudyResult
        The study (``braking.study``); failed runs are left out and counted
        in the title.
    path : str or os.PathLike
        The figure file; its extension gives the format.

    Returns
    -------
    pathlib.Path
        The file written (whole or not at all).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        For an unusable path or an unsupported format.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    check_figure_path(path)
    table = result.frame
    ok = table[(table["error"] == "") & np.isfinite(table["pressure_rate"])]
    dropped = len(table) - len(ok)
    fig = (_fraction if result.sampled else _envelope)(plt, ok)
    if dropped:
        fig.suptitle(f"{dropped} of {len(table)} runs left out (failed, or not a trapezoid)",
                     fontsize=9)
    try:
        return save_figure(fig, path, dpi=110)
    finally:
        plt.close(fig)


def _panels(plt, n, width=4.2, height=3.2):
    cols = min(n, 4)
    rows = -(-n // cols)
    fig, axs = plt.subplots(rows, cols, figsize=(width * cols, height * rows),
                            constrained_layout=True, squeeze=False)
    for ax in axs.flat[n:]:
        ax.set_visible(False)
    return fig, list(axs.flat[:n])


def _envelope(plt, table):
    grips = [g for g in GRIP_SURFACES if g in set(table["grip"])]
    by_grip = len(grips) > 1 or table["speed_kmh"].nunique() == 1
    y_name, panel_name = ("grip", "speed_kmh") if by_grip else ("speed_kmh", "grip")
    groups = list(table.groupby(["rider", panel_name], sort=False))
    if len(groups) > MAX_PANELS:
        raise BikemodelsError(f"--plot: {len(groups)} panels (riders x "
                              f"{'speeds' if by_grip else 'grips'}); at most {MAX_PANELS}")
    fig, axs = _panels(plt, len(groups))
    for ax, ((who, panel), rows) in zip(axs, groups):
        levels = grips if by_grip else sorted(rows["speed_kmh"].unique())
        y = rows[y_name].map({v: k for k, v in enumerate(levels)}).to_numpy(float)
        rates = np.sort(rows["pressure_rate"].unique())
        grid = rows.pivot_table(index=y_name, columns="pressure_rate",
                                values="stopping_distance").reindex(index=levels, columns=rates)
        if grid.shape[0] > 1 and grid.shape[1] > 1 and np.isfinite(grid.to_numpy()).any():
            cs = ax.contour(rates, np.arange(len(levels)), grid.to_numpy(), levels=6,
                            colors="k", linewidths=0.6)
            ax.clabel(cs, fmt="%.1f m", fontsize=7)
        for outcome in OUTCOMES:
            mine = (rows["outcome"] == outcome).to_numpy()
            if mine.any():
                ax.scatter(rows["pressure_rate"][mine], y[mine], s=28, color=COLOURS[outcome],
                           label=outcome, zorder=3)
        ax.set_yticks(range(len(levels)), [str(v) for v in levels])
        ax.set_ylim(-0.5, len(levels) - 0.5)
        ax.set_xlabel("pressure rise rate [bar/s]")
        ax.set_ylabel("grip" if by_grip else "speed [km/h]")
        where = f"{panel:g} km/h" if by_grip else f"{panel} grip"
        ax.set_title(f"{who}, {where}  (contours: stopping distance)", fontsize=9)
        ax.legend(fontsize=7, loc="best")
    return fig


def _fraction(plt, table):
    grips = [g for g in GRIP_SURFACES if g in set(table["grip"])]
    fig, axs = _panels(plt, len(grips))
    for ax, grip in zip(axs, grips):
        rows = table[table["grip"] == grip]
        for speed, at in rows.groupby("speed_kmh"):
            share = at.groupby("pressure_rate")["outcome"].apply(lambda o: (o == "nose-over").mean())
            riders = at.groupby("pressure_rate").size().min()
            ax.plot(share.index, share.to_numpy(), marker="o", ms=3,
                    label=f"{speed:g} km/h ({riders} riders)")
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("pressure rise rate [bar/s]")
        ax.set_ylabel("fraction of riders nosing over")
        ax.set_title(f"{grip} grip", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    return fig
