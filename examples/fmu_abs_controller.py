"""
An anti-lock controller around the braking FMU
==============================================

The anti-lock controller of abs_controller.py around the braking plant's FMU:
controlled against uncontrolled stops from 20 km/h on the four grips. Run from
the checkout root (the figure goes to a temporary file unless ``-o`` names one)::

    python examples/fmu_abs_controller.py [-o figure.png]

For each grip the plant is exported as an FMI 3 co-simulation FMU
(``BrakingModel.export_fmu``) and stepped in 1 ms steps by FMPy's
``FMU3Slave``, as any FMI importer would, twice: with the controller setting
the front brake pressure before each step from the FMU's outputs (front
pressure up at 700 bar/s below 6 % front slip, down above 12 %, at most
100 bar), and with the same 700 bar/s rise to 100 bar, held, without it. A
stop ends when the bike is slower than the controller's 0.5 m/s, or as a
nose-over once the frame pitches past the vertical (the rider over the bars).
The table gives the time, the distance (the speed integrated by the
trapezoidal rule), the peak pitch rate (positive nose down) and the peak
front slip as the controller reads it, (v - omega_F R0) / v with v the rear
hub's speed (once the rear lifts, the rear hub swings forward and it no
longer is the front tyre's slip); the figure the speeds, the pitch rate and
the pressure.

The controller is ``python_control`` of abs_controller.py, the line-by-line
twin of the C controller ``BrakingPlant.run`` calls in the plant's own loop
(tests/fmu/test_fmu_abs_example.py checks that both give the same run).
"""
import argparse
import math
import tempfile
from pathlib import Path

import fmpy
import numpy as np
from fmpy.fmi3 import FMU3Slave

from abs_controller import BAR, fmu_settings, fmu_speeds, python_control
from bikemodels.braking import BrakingModel
from bikemodels.errors import BikemodelsError
from bikemodels.figures import check_figure_path, save_figure

GRIPS = ("good", "normal", "bad", "worst")
SPEED = 20 / 3.6  # m/s
DT = 1e-3  # s, one doStep
RISE, LEVEL = 700 * BAR, 100 * BAR  # the uncontrolled input: the controller's rise and cap
MAX_TIME = 10.0  # s


class FmuPlant:
    """One instance of an extracted braking FMU: outputs by name, one doStep
    of ``DT`` with the front pressure held over it."""

    def __init__(self, folder):
        md = fmpy.read_model_description(folder)
        refs = {v.name: v.valueReference for v in md.modelVariables}
        self.names = [v.name for v in md.modelVariables if v.causality == "output"]
        self._outputs = [refs[n] for n in self.names]
        self._p_front = refs["p_front"]
        self._fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=folder,
                              modelIdentifier=md.coSimulation.modelIdentifier,
                              instanceName="plant")
        self._fmu.instantiate()
        self._fmu.enterInitializationMode(startTime=0.0)
        self._fmu.exitInitializationMode()
        self.t = 0.0

    def outputs(self) -> dict:
        return dict(zip(self.names, self._fmu.getFloat64(self._outputs)))

    def step(self, p_front) -> dict:
        self._fmu.setFloat64([self._p_front], [p_front])
        self._fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=DT)
        self.t += DT
        return self.outputs()

    def free(self):
        self._fmu.terminate()
        self._fmu.freeInstance()


def stop(model, folder, controlled) -> dict:
    """One stop: the FMU's outputs at each row (after each step), the
    pressure held from each row on (NaN at the last) and how it ended."""
    fmu = FmuPlant(folder)
    state = fmu_settings(model, DT)
    rows, pressures, end = [fmu.outputs()], [], "time limit"
    while fmu.t < MAX_TIME:
        out = rows[-1]
        if out["pitch"] > math.pi / 2:
            end = "nose-over"
            break
        if controlled:
            p = python_control(state, fmu_speeds(model, out["vehicle_speed"],
                                                 out["front_wheel_speed"]))
        else:
            p = None if out["vehicle_speed"] < state.v_stop else min(len(rows) * DT * RISE, LEVEL)
        if p is None:
            end = "stopped"
            break
        pressures.append(p)
        rows.append(fmu.step(p))
    fmu.free()
    run = {name: np.array([row[name] for row in rows]) for name in fmu.names}
    run["time"] = DT * np.arange(len(rows))
    run["p_front"] = np.append(pressures, np.nan)
    run["end"] = end
    return run


def summary(run) -> dict:
    v, w = run["vehicle_speed"], run["front_wheel_speed"]
    return {"end": run["end"], "time": run["time"][-1],
            "distance": float(np.trapezoid(v, run["time"])),
            "peak pitch rate": float(run["pitch_rate"].max()),
            "peak slip": float(((v - w) / v).max())}


def compare(folder) -> dict:
    """{grip: {"controlled": run, "uncontrolled": run}}; the FMUs in ``folder``."""
    results = {}
    for grip in GRIPS:
        model = BrakingModel.for_rider("test_rider", grip=grip)
        path = model.export_fmu(Path(folder) / f"{grip}.fmu", speed=SPEED)
        unzipped = fmpy.extract(str(path), str(Path(folder) / grip))
        results[grip] = {mode: stop(model, unzipped, mode == "controlled")
                         for mode in ("controlled", "uncontrolled")}
    return results


def table(results) -> str:
    lines = ["| grip | run | end | time [s] | distance [m] | peak pitch rate [rad/s] | "
             "peak slip |", "|---|---|---|---:|---:|---:|---:|"]
    for grip, runs in results.items():
        for mode, run in runs.items():
            s = summary(run)
            lines.append(f"| {grip} | {mode} | {s['end']} | {s['time']:.3f} | "
                         f"{s['distance']:.2f} | {s['peak pitch rate']:.2f} | "
                         f"{s['peak slip']:.3f} |")
    return "\n".join(lines)


def figure(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, len(results), figsize=(4 * len(results), 8), sharex=True,
                             sharey="row", layout="constrained")
    for column, (grip, runs) in zip(axes.T, results.items()):
        column[0].set_title(f"{grip} grip")
        for mode, style in (("controlled", "-"), ("uncontrolled", "--")):
            run = runs[mode]
            t = run["time"]
            column[0].plot(t, run["vehicle_speed"], "C0" + style, label=f"bike, {mode}")
            column[0].plot(t, run["front_wheel_speed"], "C1" + style,
                           label=f"front wheel, {mode}")
            column[1].plot(t, run["pitch_rate"], "C2" + style, label=mode)
            column[2].plot(t, run["p_front"] / BAR, "C3" + style, label=mode)
        column[2].set_xlabel("time [s]")
    axes[0, 0].set_ylabel("speed [m/s]")
    axes[1, 0].set_ylabel("pitch rate [rad/s], nose down")
    axes[2, 0].set_ylabel("front pressure [bar]")
    axes[0, -1].legend(fontsize="small")
    axes[1, -1].legend(fontsize="small")
    fig.suptitle("anti-lock controller around the braking FMU (FMPy), from 20 km/h")
    save_figure(fig, path, dpi=90)  # whole or not at all
    plt.close(fig)


def main(argv=None):
    """Run the comparison, print its table, write its figure; the figure's path."""
    parser = argparse.ArgumentParser(
        description="The anti-lock controller around the braking FMU on the four grips.")
    parser.add_argument("-o", "--output", type=Path, help="write the figure to this file")
    args = parser.parse_args(argv)
    if args.output:
        try:  # before the runs
            check_figure_path(args.output)
        except BikemodelsError as exc:
            parser.error(str(exc))
    with tempfile.TemporaryDirectory() as folder:
        results = compare(folder)
    print(table(results))
    path = args.output or Path(tempfile.mkdtemp(prefix="fmu_abs_controller-")) / "figure.png"
    figure(results, path)
    print(f"figure: {path}")
    return path


if __name__ == "__main__":
    figure_png = main()  # a module-level path: the docs gallery shows the file

# %%
# What the runs show
# ------------------
# On the worst grip (wet cobblestones, peak adhesion 0.38) the uncontrolled
# front wheel locks after 82 ms and the bike slides 10.0 m; the controller
# keeps the slip at most 8 % and stops it in 7.1 m. On the other three grips
# the peak adhesion (0.80 to 1.17) exceeds the quasi-static tip-over limit
# c/h = 0.67 (c: the combined centre of mass behind the front contact, h: its
# height): the rear lifts after 0.14 s, at 4-7 % slip, below the 12 % at
# which the controller releases, so an anti-lock controller, which reads only
# the slip, does not prevent the nose-over; releasing from 0.19 s on, it
# lowers the first pitch-rate peak (about 1.95 against 2.47 rad/s) and delays
# the going-over by 0.10-0.15 s, too late. An anti-nose-over controller needs
# the pitch: the IMU's pitch rate or the rear wheel's load.
# tests/fmu/test_fmu_abs_example.py checks that every controlled stop is the
# run of the C controller loop to 1e-12, that the nose-overs are exactly the
# grips above c/h, and that on the worst grip the controller stops shorter.
