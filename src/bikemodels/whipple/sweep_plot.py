"""Contour plots of a parameter sweep: weave speed, capsize speed, stable-range width."""
from __future__ import annotations

import numpy as np

from ..errors import BikemodelsError
from ..figures import check_figure_path, save_figure


def check_plot_path(path, axes):
    """Refuse a sweep figure that cannot be drawn, before the sweep runs.

    Parameters
    ----------
    path : str or os.PathLike
        The figure file asked for.
    axes : dict
        The sweep's axes (name -> values): one or two, of two values or more.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        For an unusable path or format, or axes the figure cannot show.
    """
    check_figure_path(path)
    if not 1 <= len(axes) <= 2 or any(len(v) < 2 for v in axes.values()):
        raise BikemodelsError("--plot needs one or two varied parameters with at least two values each")


def plot_sweep(result, path, title=None):
    """Write the figure of a sweep: weave speed, capsize speed and the widest
    self-stable range [m/s] over the grid (lines for one varied parameter,
    filled contours for two).

    Parameters
    ----------
    result : SweepResult
        The sweep.
    path : str or os.PathLike
        The figure file; its extension gives the format.
    title : str, optional
        The figure's title.

    Returns
    -------
    pathlib.Path
        The file written (whole or not at all).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        As :func:`check_plot_path`.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    check_plot_path(path, result.axes)
    names = list(result.axes)
    columns = [("weave_speed", "weave speed [m/s]"), ("capsize_speed", "capsize speed [m/s]"),
               ("stable_width", "widest self-stable range [m/s]")]
    fig, axs = plt.subplots(1, 3, figsize=(13, 4), constrained_layout=True)
    for ax, (col, label) in zip(axs, columns):
        z = result.grid(col)
        if len(names) == 1:
            ax.plot(result.axes[names[0]], z)
            ax.set_ylabel(label)
        else:
            x, y = result.axes[names[0]], result.axes[names[1]]
            if np.isfinite(z).any():
                cs = ax.contourf(x, y, z.T, levels=15)
                fig.colorbar(cs, ax=ax)
                ax.contour(x, y, z.T, levels=cs.levels, colors="k", linewidths=0.3)
            ax.set_ylabel(f"{names[1]} [m]" if names[1].startswith("rc") else names[1])
            ax.set_title(label + ("  (blank: none in range)" if np.isnan(z).any() else ""), fontsize=9)
        ax.set_xlabel(f"{names[0]} [m]" if names[0].startswith("rc") else names[0])
    if title:
        fig.suptitle(title)
    try:
        return save_figure(fig, path, dpi=110)
    finally:
        plt.close(fig)
