"""The instruments' cost per step of the braking plant (bm_sensors.c).

The plant (test rider, worst grip, 20 km/h) is stepped at 1 ms through the
lock-up input (the front line to 100 bar at 1500 bar/s) for 500 steps:
without instruments, with them at their defaults (SensorSpec()), with a
sample-and-hold and noise on every channel, and as an FMU (FMI 3, stepped
by FMPy's FMU3Slave: set the inputs, doStep, get every output, the
instruments always on). Interleaved rounds, the best of each; each round
starts a fresh plant (not timed). Then what a step with instruments adds,
split: the instruments' reading of the state alone (accelerations, the
generated sensor output and the C instruments, ``_read_current``) and the C
instruments alone on one row (``Instruments.read_row``).

    .venv/bin/python -m bench.bench_sensors
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

from bench.installed import require_installed_package
from bench.machine import banner
from bench.tables import ratio
from bench.timing import interleaved_best

KMH, BAR, DT = 1 / 3.6, 1e5, 1e-3
STEPS = 500
ROUNDS = 5


def ramp(k):
    return min(k * DT * 1500 * BAR, 100 * BAR)


def plant_loop(model, spec):
    """Seconds per step of a fresh plant through the input (and the slowest step)."""
    plant = model.plant(20 * KMH, sensors=spec)
    worst, start = 0.0, time.perf_counter()
    for k in range(STEPS):
        t0 = time.perf_counter()
        plant.step(DT, ramp(k))
        worst = max(worst, time.perf_counter() - t0)
    return (time.perf_counter() - start) / STEPS, worst


def fmu_loop(fmu_path, folder):
    """The same through the FMU: set p_front, doStep, get every output."""
    import fmpy
    from fmpy.fmi3 import FMU3Slave

    md = fmpy.read_model_description(folder)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=folder,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    fmu.instantiate()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    worst, start = 0.0, time.perf_counter()
    for k in range(STEPS):
        t0 = time.perf_counter()
        fmu.setFloat64([vr["p_front"]], [ramp(k)])
        fmu.doStep(currentCommunicationPoint=k * DT, communicationStepSize=DT)
        fmu.getFloat64(outputs)
        worst = max(worst, time.perf_counter() - t0)
    elapsed = (time.perf_counter() - start) / STEPS
    fmu.terminate()
    fmu.freeInstance()
    return elapsed, worst


def main():
    require_installed_package()
    banner("bench_sensors: the braking plant's instruments, per 1 ms step through a lock-up")
    import fmpy

    from bikemodels.braking import BrakingModel, SensorSpec

    model = BrakingModel.for_rider("test_rider", grip="worst")
    noisy = SensorSpec(sample_rate=333.0, accel_noise=0.3, gyro_noise=0.02,
                       pressure_noise=0.3 * BAR, seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        fmu_path = model.export_fmu(Path(tmp) / "plant.fmu", speed=20 * KMH)
        folder = fmpy.extract(str(fmu_path), str(Path(tmp) / "unzipped"))
        cases = {"Plant.step, no instruments": lambda: plant_loop(model, None),
                 "Plant.step, SensorSpec()": lambda: plant_loop(model, SensorSpec()),
                 "Plant.step, hold + noise": lambda: plant_loop(model, noisy),
                 "FMU doStep (FMPy), instruments on": lambda: fmu_loop(fmu_path, folder)}
        best = {name: (float("inf"), float("inf")) for name in cases}
        for _ in range(ROUNDS):
            for name, fn in cases.items():
                per_step, worst = fn()
                best[name] = (min(best[name][0], per_step), min(best[name][1], worst))
    base = best["Plant.step, no instruments"][0]
    print(f"\n{'case':38s} {'per step':>10s} {'slowest':>10s} {'vs no instruments':>18s}")
    for name, (per_step, worst) in best.items():
        print(f"{name:38s} {per_step * 1e6:8.1f} us {worst * 1e6:8.1f} us "
              f"{ratio(per_step, base):>18s}")

    # what the instruments add to a step, split
    plant = model.plant(20 * KMH, sensors=SensorSpec())
    for k in range(100):
        plant.step(DT, ramp(k))
    instruments = plant._instruments
    parts = interleaved_best({
        "reading the state (_read_current)": plant._read_current,
        "C instruments alone (read_row)": lambda: instruments.read_row(
            0.1, 0.01, 0.0, -5.0, 0.0, 10.0, 10.0, 50.0, 50.0, 50 * BAR, 0.0),
    })
    print()
    for name, seconds in parts.items():
        print(f"{name:38s} {seconds * 1e6:8.1f} us {ratio(seconds, base):>29s} of a step")


if __name__ == "__main__":
    main()
