"""Figures of stability results, in the convention of Meijaard et al. (2007)
figure 3 and BicycleParameters: eigenvalues against forward speed, real
parts solid, imaginary parts dashed, one colour per mode, the self-stable
speed range shaded."""
from __future__ import annotations

import numpy as np

from ..figures import FORMATS, check_figure_path, save_figure  # noqa: F401 (FORMATS re-exported)

#: The name the Whipple CLI and older callers use.
check_plot_path = check_figure_path

#: Colour per mode (matplotlib's default cycle, so it prints and projects well).
MODE_COLOURS = {"weave": "tab:blue", "capsize": "tab:red", "caster": "tab:green",
                "other": "tab:gray"}


def plot_eigenvalues(result, path, title=None, *, ylim=None):
    """Write the eigenvalue-versus-speed figure of a stability result.

    In the convention of Meijaard et al. (2007) figure 3: real parts solid,
    imaginary parts dashed (positive branch only, where non-zero), one colour
    per mode, the self-stable ranges shaded, the weave and capsize speeds
    marked where they lie inside the plotted range. The file is written whole
    or not at all (a temporary file renamed into place).

    Parameters
    ----------
    result : ~bikemodels.whipple.stability.StabilityResult
        E.g. from :meth:`~bikemodels.whipple.model.Whipple.stability`.
    path : str or os.PathLike
        The figure file; the format follows its extension (.png, .pdf, .svg).
    title : str, optional
        The axes' title.
    ylim : tuple of float, optional
        (lo, hi) of the eigenvalue axis [1/s]; default automatic.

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
    # A bare Figure (no pyplot): needs no display and leaves the caller's
    # backend and open figures alone.
    from matplotlib.figure import Figure

    v = np.asarray(result.speeds, dtype=float)
    fig = Figure(figsize=(7.0, 4.8), constrained_layout=True)
    ax = fig.subplots()
    _draw(ax, result, v)
    if ylim is not None:
        ax.set_ylim(*ylim)
    if v[-1] > v[0]:
        ax.set_xlim(v[0], v[-1])
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel("eigenvalue [1/s]")
    if title:
        ax.set_title(title)
    ax.legend(loc="best", fontsize="small", framealpha=0.9)
    return save_figure(fig, path, dpi=150)


def _draw(ax, result, v):
    ax.axhline(0.0, color="black", linewidth=0.8)
    for k, (lo, hi) in enumerate(result.stable_ranges):
        ax.axvspan(lo, hi, color="0.85", zorder=0,
                   label="self-stable" if k == 0 else None)
    for mode, colour in MODE_COLOURS.items():
        if not (np.asarray(result.modes) == mode).any():
            continue
        vals = result.mode_values(mode)
        marker = "o" if v.size == 1 else None
        for j in range(vals.shape[1]):
            ax.plot(v, vals[:, j].real, color=colour, linestyle="-", linewidth=1.6,
                    marker=marker, label=f"{mode} (real)" if j == 0 else None)
        imag = vals[:, 0].imag
        # oscillatory where imag > 0; keep the neighbouring zeros so the
        # dashed curve starts on the axis at the double root
        keep = imag > 0.0
        keep[:-1] |= keep[1:].copy()
        keep[1:] |= (imag[:-1] > 0.0)
        imag = np.where(keep, imag, np.nan)
        if np.isfinite(imag).any():
            ax.plot(v, imag, color=colour, linestyle="--", linewidth=1.4,
                    label=f"{mode} (imaginary)")
    for name, speed in (("$v_w$", result.weave_speed), ("$v_c$", result.capsize_speed)):
        # a critical speed is a strict crossing inside the scan, never its edge
        if speed is not None and v[0] < speed < v[-1]:
            ax.axvline(speed, color="0.4", linestyle=":", linewidth=1.0)
            ax.annotate(name, (speed, 1.0), xycoords=("data", "axes fraction"),
                        xytext=(2, -12), textcoords="offset points", color="0.3")


#: Line style per mode in the overlaid figure (colour is the crown radius).
MODE_STYLES = {"weave": "-", "capsize": "--", "caster": ":", "other": "-."}


def plot_real_parts(results, labels, path, title=None):
    """Write the real parts of the eigenvalues [1/s] of several stability
    results overlaid against speed [m/s], as the crowned-wheel paper's
    figure 1.

    One colour per result, one line style per mode (weave solid, capsize
    dashed, caster dotted), each weave speed (circle) and capsize speed
    (square) marked on the zero line. The vertical range covers the weave
    and capsize real parts (the fast caster root may run below it). The
    file is written whole or not at all.

    Parameters
    ----------
    results : sequence of ~bikemodels.whipple.stability.StabilityResult
        One per crown pair.
    labels : sequence of str
        The legend entry of each result, in the same order.
    path : str or os.PathLike
        The figure file; the format follows its extension (.png, .pdf, .svg).
    title : str, optional
        The axes' title.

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

    fig = Figure(figsize=(7.5, 5.0), constrained_layout=True)
    ax = fig.subplots()
    ax.axhline(0.0, color="black", linewidth=0.8)
    colours = [f"C{k % 10}" for k in range(len(results))]
    low, high = [], []
    for result, label, colour in zip(results, labels, colours):
        v = np.asarray(result.speeds, dtype=float)
        for mode, style in MODE_STYLES.items():
            if not (np.asarray(result.modes) == mode).any():
                continue
            vals = result.mode_values(mode).real
            if mode in ("weave", "capsize"):
                low.append(np.nanmin(vals))
                high.append(np.nanmax(vals))
            for j in range(vals.shape[1]):
                ax.plot(v, vals[:, j], color=colour, linestyle=style, linewidth=1.4,
                        label=label if (mode == "weave" and j == 0) else None)
        for speed, marker in ((result.weave_speed, "o"), (result.capsize_speed, "s")):
            if speed is not None and v[0] < speed < v[-1]:
                ax.plot([speed], [0.0], marker=marker, color=colour, markersize=5)
    if low:
        span = max(high) - min(low)
        ax.set_ylim(min(low) - 0.05 * span, max(high) + 0.05 * span)
    v_all = np.concatenate([np.asarray(r.speeds, dtype=float) for r in results])
    if v_all.max() > v_all.min():
        ax.set_xlim(v_all.min(), v_all.max())
    # the line styles, once, in black
    for mode, style in MODE_STYLES.items():
        if mode != "other":
            ax.plot([], [], color="black", linestyle=style, label=mode)
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel("real part of eigenvalue [1/s]")
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(loc="best", fontsize="small", framealpha=0.9)
    return save_figure(fig, path, dpi=150)
