"""
An anti-lock controller in the plant's C loop
=============================================

The textbook anti-lock controller of ``examples/abs_controller.c`` (front
pressure up at 700 bar/s below 6 % front slip, down at 700 bar/s above
12 %, held in between, at most 100 bar) runs inside the braking plant's own
C loop (:meth:`bikemodels.braking.plant.BrakingPlant.run`, no Python per
step), on the worst grip from 20 km/h. Without control the same pressure
rise locks the front wheel. How it is built and called:
:doc:`/guide/control`; its ctypes side is ``examples/abs_controller.py``.

.. literalinclude:: /../examples/abs_controller.c
   :language: c

Run from the checkout root (it needs a C compiler)::

    .venv/bin/python examples/abs_braking.py
"""
import ctypes
import importlib
import importlib.util
import sys
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from bikemodels.braking import BrakingModel

# the controller's C prototype, int (double t, const double *y, const double *q,
# const double *u, double *r, void *user); imported by name because the
# gallery's name resolver cannot walk the compiled-extension package
CONTROLLER = importlib.import_module("bikemodels._native.braking_ebike").CONTROLLER

# abs_controller.py beside this file (examples/ is not a package); the
# gallery runs the example with its folder as argv[0]'s
HERE = Path(sys.argv[0]).resolve().parent
_spec = importlib.util.spec_from_file_location("abs_controller", HERE / "abs_controller.py")
abs_controller = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(abs_controller)

KMH, BAR, DT = 1 / 3.6, 1e5, 1e-3

# %%
# The controller in the C loop
# ----------------------------
# Compiled into a temporary folder; the plant calls it before every 1 ms
# step until it stops the run below 0.5 m/s.
model = BrakingModel.for_rider("test_rider", grip="worst")
control = abs_controller.build(tempfile.mkdtemp(prefix="abs_controller-"), CONTROLLER)
state = abs_controller.settings(model, DT)
with_abs = model.plant(20 * KMH).run(DT, 10_000, control, ctypes.pointer(state))
print(with_abs[["time", "vehicle_speed", "front_wheel_speed", "p_front"]].iloc[::250])

# %%
# Without control
# ---------------
# The same 700 bar/s rise to 100 bar, held: a Python loop of
# :meth:`~bikemodels.braking.plant.BrakingPlant.step`.
plant = model.plant(20 * KMH)
rows, k = [plant.outputs()], 0
while rows[-1]["vehicle_speed"] >= 0.5:
    rows.append(plant.step(DT, p_front=min(k * DT * 700 * BAR, 100 * BAR)))
    k += 1
locked = {key: [r[key] for r in rows] for key in ("time", "vehicle_speed", "front_wheel_speed")}
print(f"stands (0.5 m/s) after {with_abs.time.iloc[-1]:.2f} s with the controller, "
      f"{locked['time'][-1]:.2f} s without")

# %%
# Speeds and pressure
# -------------------
# Vehicle speed and front wheel speed (as a rolling speed), and the front
# brake pressure the controller sets.
fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5), constrained_layout=True)
top.plot(with_abs.time, with_abs.vehicle_speed, color="tab:blue", label="vehicle, anti-lock")
top.plot(with_abs.time, with_abs.front_wheel_speed, color="tab:blue", ls="--",
         label="front wheel, anti-lock")
top.plot(locked["time"], locked["vehicle_speed"], color="tab:red", label="vehicle, no control")
top.plot(locked["time"], locked["front_wheel_speed"], color="tab:red", ls="--",
         label="front wheel, no control")
top.set_ylabel("speed [m/s]")
top.legend(fontsize="small")
bottom.plot(with_abs.time, with_abs.p_front / BAR, color="tab:blue")
bottom.set_ylabel("front pressure [bar]")
bottom.set_xlabel("time [s]")
plt.show()
