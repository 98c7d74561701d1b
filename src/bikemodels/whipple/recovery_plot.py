"""The figure of a recovery map: recovered kick against speed, one curve per
crown pair, each pair's linear self-stable range shaded in its colour."""
from __future__ import annotations

import numpy as np

from ..figures import check_figure_path, save_figure

#: The name the CLI uses, as for the other figures.
check_plot_path = check_figure_path


def plot_recovery(result, path, title=None):
    """Write the figure of a recovery map: the recovered kick [rad or rad/s]
    against speed [m/s], one curve per crown pair (the smaller of the two
    kick signs per speed), each pair's linear self-stable range shaded in
    its colour.

    A failing kick that recovers again at a larger kick (a gap) is marked
    with an open circle; a dashed line marks the largest kick scanned (a
    curve on it recovered from every kick). The file is written whole or
    not at all.

    Parameters
    ----------
    result : ~bikemodels.whipple.recovery_map.RecoveryMap
        From :func:`~bikemodels.whipple.recovery_map.recovery`.
    path : str or os.PathLike
        The figure file; the format follows its extension (.png, .pdf, .svg).
    title : str, optional
        Put before the axes' title (e.g. the parameter source).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Naming ``path``: an unsupported extension, a missing or unwritable
        folder, or a path that is not a regular file.
    """
    path = check_plot_path(path)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.8), constrained_layout=True)
    ax = fig.subplots()
    groups = result.frame.groupby(["rear_crown", "front_crown"], sort=False)
    fronts = result.frame["front_crown"].nunique()
    for k, ((rear, front), rows) in enumerate(groups):
        colour = f"C{k % 10}"
        label = f"rear crown {rear:g} m" + (f", front {front:g} m" if fronts > 1 else "")
        v = rows["speed"].to_numpy(dtype=float)
        kick = rows["recovered"].to_numpy(dtype=float)
        ax.plot(v, kick, color=colour, marker="." if v.size < 60 else None, linewidth=1.6,
                label=label)
        gaps = (rows["gaps_positive"] | rows["gaps_negative"]).to_numpy(dtype=bool)
        if gaps.any():
            ax.plot(v[gaps], kick[gaps], linestyle="none", marker="o", markerfacecolor="none",
                    color=colour, markersize=7,
                    label="larger kicks recover again (gap)" if k == 0 else None)
        for j, (lo, hi) in enumerate(result.stable_ranges[(rear, front)]):
            ax.axvspan(lo, hi, color=colour, alpha=0.12, zorder=0,
                       label="linear self-stable" if (k == 0 and j == 0) else None)
    # a curve on this line recovered from every kick scanned: the basin is larger
    ax.axhline(result.max_kick, color="0.5", linestyle="--", linewidth=0.9,
               label="largest kick scanned")
    speeds = result.frame["speed"].to_numpy(dtype=float)
    if speeds.max() > speeds.min():
        ax.set_xlim(speeds.min(), speeds.max())
    ax.set_ylim(0.0, 1.08 * result.max_kick)
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel(f"largest {result.kind} kick recovered from [{result.unit}]")
    heading = f"recovery from a {result.kind} kick, {result.horizon:g} s horizon"
    ax.set_title(f"{title}: {heading}" if title else heading, fontsize=10)
    if np.isfinite(result.frame["recovered"].to_numpy(dtype=float)).any():
        ax.legend(loc="best", fontsize="small", framealpha=0.9)
    return save_figure(fig, path, dpi=150)
