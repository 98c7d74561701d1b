"""The braking manoeuvre as the paper's figs. 7-9: one panel per signal,
shared time axis (from the start of braking), events marked."""
from __future__ import annotations

from ..figures import check_figure_path, save_figure
# (column, scale, label) in the order of Maier et al. 2017 figs. 7-9
PANELS = [
    ("front_pressure", 1e-5, "brake pressure [bar]"),
    (("front_wheel_speed", "rear_wheel_speed"), 3.6, "wheel speed [km/h]"),
    ("front_brake_slip", 100.0, "front brake slip [%]"),
    ("pitch_rate", 57.29577951308232, "pitch rate [deg/s]"),
    ("rear_lift_height", 1000.0, "rear lift-off [mm]"),
    ("fork_deflection", 1000.0, "fork deflection [mm]"),
    ("sensor_acceleration", 1.0, "long. acceleration [m/s²]"),
]
EVENT_STYLE = {"front_lockup": ("tab:red", "lock-up"), "rear_liftoff": ("tab:orange", "lift-off"),
               "rear_landing": ("tab:green", "landing"), "nose_over": ("black", "nose-over")}


def plot_manoeuvre(result, path, title=None):
    """Write the figure of a braking run as the paper's figs. 7-9: pressure,
    wheel speeds, front slip, pitch rate, rear lift, fork deflection and the
    sensor's acceleration against time, events marked.

    Parameters
    ----------
    result : BrakingResult
        The run (``braking.run``).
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
        For an unusable path or an unsupported format.
    """
    path = check_figure_path(path)
    from matplotlib.figure import Figure

    df = result.signals
    fig = Figure(figsize=(7.5, 10.0), constrained_layout=True)
    axes = fig.subplots(len(PANELS), 1, sharex=True)
    for ax, (columns, scale, label) in zip(axes, PANELS):
        for col in (columns if isinstance(columns, tuple) else (columns,)):
            ax.plot(df.time, df[col] * scale, lw=1.2, label=col.replace("_", " "))
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
        if isinstance(columns, tuple):
            ax.legend(fontsize=7, loc="best")
        for name, event in result.events.items():
            if event is not None:
                colour, text = EVENT_STYLE[name]
                ax.axvline(event["time"], color=colour, lw=0.9, ls="--")
    for name, event in result.events.items():
        if event is not None:
            colour, text = EVENT_STYLE[name]
            axes[0].annotate(text, (event["time"], 1.0), xycoords=("data", "axes fraction"),
                             fontsize=7, color=colour, rotation=90, va="top", ha="right")
    axes[-1].set_xlabel("time from the start of braking [s]")
    if title:
        axes[0].set_title(title, fontsize=10)
    return save_figure(fig, path)


# (scale, label) of each measured signal in the calibration figure
CALIBRATION_PANELS = {
    "vehicle_speed": (3.6, "vehicle speed [km/h]"),
    "front_wheel_speed": (3.6, "front wheel speed [km/h]"),
    "rear_wheel_speed": (3.6, "rear wheel speed [km/h]"),
    "pitch_rate": (57.29577951308232, "pitch rate [deg/s]"),
    "fork_deflection": (1000.0, "fork travel [mm]"),
}


def plot_calibration(calibration, path, title=None):
    """Write the measured-against-fitted figure of a Calibration: the
    pressure that drove both, then each measured signal with the model's.

    Parameters
    ----------
    calibration : Calibration
        The fit (``braking.calibrate``), with its measurement.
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
        For an unusable path or an unsupported format.
    """
    path = check_figure_path(path)
    from matplotlib.figure import Figure

    m = calibration.measurement
    names = list(m.signals)
    fig = Figure(figsize=(7.5, 2.0 + 1.6 * len(names)), constrained_layout=True)
    axes = fig.subplots(len(names) + 1, 1, sharex=True, squeeze=False)[:, 0]
    axes[0].plot(m.pressure.time, m.pressure.front * 1e-5, lw=1.2, color="black",
                 label="front")
    if m.pressure.rear is not None:
        axes[0].plot(m.pressure.time, m.pressure.rear * 1e-5, lw=1.0, color="grey",
                     label="rear")
    axes[0].set_ylabel("measured pressure [bar]", fontsize=8)
    for ax, name in zip(axes[1:], names):
        scale, label = CALIBRATION_PANELS[name]
        ax.plot(m.time, m.signals[name] * scale, ".", ms=2, color="tab:grey", label="measured")
        ax.plot(m.time, calibration.fitted[name] * scale, lw=1.3, color="tab:blue",
                label="fitted")
        ax.set_ylabel(label, fontsize=8)
        ax.annotate(f"RMS {calibration.residual_rms[name] * scale:.3g}", (0.99, 0.05),
                    xycoords="axes fraction", ha="right", fontsize=7)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[-1].set_xlabel("time from the start of braking [s]")
    if title:
        axes[0].set_title(title, fontsize=10)
    return save_figure(fig, path)
