"""The braking plant's FMU (FMI 3 co-simulation) against the plant in Python
and the C controller loop, per 1 ms step; and the export.

Two runs of the test rider on worst grip from 20 km/h, 1 ms steps:
  lock-up:   front pressure 1500 bar/s to 100 bar, held, 1 s (the wheel locks
             at ~0.08 s), no controller: each step sets the pressure and
             takes one plant step, by
             - BrakingPlant.step (the Python API: checks, an output dict),
             - the native Plant.step (the compiled step through Cython),
             - FMPy's FMU3Slave (setFloat64, doStep),
             - the binary's fmi3SetFloat64 and fmi3DoStep called directly by
               ctypes (the FMU's own cost, FMPy's Python layer removed);
  anti-lock: the controller of examples/abs_controller closing the loop
             until 0.5 m/s (2,317 steps): the compiled abs_controller.c in
             the plant's C loop (BrakingPlant.run, its output table
             included) against its Python twin around the FMU, reading the
             FMU's speeds and setting its pressure, through FMPy and through
             direct ctypes calls.
Each case is a whole run, timed step by step (perf_counter around the step,
the slowest step kept) and as a whole; the cases interleaved, the best of
five rounds. Per step, the real-time ratio is 1 ms over the cost; the target
of issue 17: the FMU within 10 % of the C loop per step. Then the export
(``BrakingModel.export_fmu``) for FMI 3 and 2: on a new model (its static
equilibrium and rolling start solved) and again on the same model.

    .venv/bin/python -m bench.bench_fmu   (after make install)
"""
from __future__ import annotations

import ctypes
import importlib.util
import tempfile
import time
from pathlib import Path


from bench.installed import require_installed_package
from bench.machine import banner
from bench.paths import ROOT

KMH, BAR = 1 / 3.6, 1e5
DT = 1e-3
SPEED = 20 * KMH
GRIP = "worst"
LOCKUP_STEPS = 1000
ROUNDS = 5
FMI3_OK = 0


def lockup_pressure(k):
    return min(k * DT * 1500 * BAR, 100 * BAR)


def load_example():
    spec = importlib.util.spec_from_file_location("abs_controller",
                                                  ROOT / "examples" / "abs_controller.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    return example


class DirectFmu:
    """An FMU3Slave instance whose value setting, getting and doStep are
    called straight through ctypes on the binary's fmi3 functions."""

    def __init__(self, folder):
        import fmpy
        from fmpy.fmi3 import FMU3Slave
        md = fmpy.read_model_description(folder)
        self.refs = {v.name: v.valueReference for v in md.modelVariables}
        self.slave = FMU3Slave(guid=md.instantiationToken, unzipDirectory=folder,
                               modelIdentifier=md.coSimulation.modelIdentifier,
                               instanceName="plant")
        self.slave.instantiate()
        self.slave.enterInitializationMode(startTime=0.0)
        self.slave.exitInitializationMode()
        model_id = md.coSimulation.modelIdentifier
        binary = Path(folder) / "binaries" / "x86_64-linux" / f"{model_id}.so"
        lib = ctypes.CDLL(str(binary))
        boolean, double, vr = ctypes.c_bool, ctypes.c_double, ctypes.c_uint32
        self.do_step = lib.fmi3DoStep
        self.do_step.argtypes = [ctypes.c_void_p, double, double, boolean] + \
            [ctypes.POINTER(boolean)] * 3 + [ctypes.POINTER(double)]
        self.do_step.restype = ctypes.c_int
        self.set_float = lib.fmi3SetFloat64
        self.get_float = lib.fmi3GetFloat64
        for f in (self.set_float, self.get_float):
            f.argtypes = [ctypes.c_void_p, ctypes.POINTER(vr), ctypes.c_size_t,
                          ctypes.POINTER(double), ctypes.c_size_t]
            f.restype = ctypes.c_int
        self.instance = self.slave.component
        self.flags = [boolean() for _ in range(3)]
        self.last = double()
        self.t = 0.0

    def references(self, *names):
        return (ctypes.c_uint32 * len(names))(*(self.refs[n] for n in names))

    def step(self, p_ref, p_value):
        if self.set_float(self.instance, p_ref, 1, p_value, 1) != FMI3_OK:
            raise RuntimeError("fmi3SetFloat64 failed")
        if self.do_step(self.instance, self.t, DT, True, *map(ctypes.byref, self.flags),
                        ctypes.byref(self.last)) != FMI3_OK:
            raise RuntimeError(f"fmi3DoStep failed at t = {self.t}")
        self.t += DT

    def free(self):
        self.slave.terminate()
        self.slave.freeInstance()


def timed_steps(step, steps, clocked):
    """Run ``step(k)`` for k = 0.. until it returns False or ``steps`` are
    done. Not ``clocked``: (wall seconds, CPU seconds of this thread, None,
    steps), timed around the loop; ``clocked``: (None, None, (the slowest
    step's CPU seconds, its k), steps), each step timed by the thread's CPU
    clock, which a shared machine's preemption does not stop."""
    k = 0
    if not clocked:
        wall, cpu = time.perf_counter(), time.thread_time()
        while k < steps and step(k) is not False:
            k += 1
        return time.perf_counter() - wall, time.thread_time() - cpu, None, k
    worst = (0.0, -1)
    while k < steps:
        tic = time.thread_time()
        if step(k) is False:
            break
        worst = max(worst, (time.thread_time() - tic, k))
        k += 1
    return None, None, worst, k


def whole_run(run):
    """(wall seconds, CPU seconds, None, ``run()``'s steps) of a run the
    caller cannot see step by step (the C loop)."""
    wall, cpu = time.perf_counter(), time.thread_time()
    steps = run()
    return time.perf_counter() - wall, time.thread_time() - cpu, None, steps


def lockup_cases(model, folder):
    import fmpy
    from fmpy.fmi3 import FMU3Slave
    md = fmpy.read_model_description(folder)
    p_ref = next(v.valueReference for v in md.modelVariables if v.name == "p_front")

    def python_api(clocked):
        plant = model.plant(SPEED)
        return timed_steps(lambda k: plant.step(DT, p_front=lockup_pressure(k)), LOCKUP_STEPS,
                           clocked)

    def native(clocked):
        plant = model.plant(SPEED).native_plant
        return timed_steps(lambda k: plant.step(DT, [lockup_pressure(k), 0.0, 0.0]),
                           LOCKUP_STEPS, clocked)

    def fmpy_slave(clocked):
        slave = FMU3Slave(guid=md.instantiationToken, unzipDirectory=folder,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
        slave.instantiate()
        slave.enterInitializationMode(startTime=0.0)
        slave.exitInitializationMode()

        def step(k):
            slave.setFloat64([p_ref], [lockup_pressure(k)])
            slave.doStep(currentCommunicationPoint=k * DT, communicationStepSize=DT)
        result = timed_steps(step, LOCKUP_STEPS, clocked)
        slave.terminate()
        slave.freeInstance()
        return result

    def direct(clocked):
        fmu = DirectFmu(folder)
        ref, value = fmu.references("p_front"), (ctypes.c_double * 1)()

        def step(k):
            value[0] = lockup_pressure(k)
            fmu.step(ref, value)
        result = timed_steps(step, LOCKUP_STEPS, clocked)
        fmu.free()
        return result

    return {"BrakingPlant.step (Python API)": python_api, "native Plant.step": native,
            "FMU: FMPy FMU3Slave doStep": fmpy_slave, "FMU: ctypes fmi3DoStep": direct}


def controller_cases(model, folder, example, control):
    """The anti-lock stop: (total seconds, slowest step, steps)."""
    import fmpy
    from bikemodels.braking.inputs import MAX_PRESSURE
    from bikemodels.braking.limits import MAX_DRIVE_TORQUE
    from fmpy.fmi3 import FMU3Slave
    md = fmpy.read_model_description(folder)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    speeds = [refs["vehicle_speed"], refs["front_wheel_speed"]]

    def c_loop(clocked):
        plant, s = model.plant(SPEED), example.settings(model, DT)
        return whole_run(lambda: len(plant.run(DT, 10_000, control, ctypes.pointer(s))) - 1)

    def c_loop_native(clocked):
        plant, s = model.plant(SPEED).native_plant, example.settings(model, DT)
        return whole_run(lambda: len(plant.run(
            DT, 10_000, control, ctypes.pointer(s), r_min=[0.0, 0.0, -MAX_DRIVE_TORQUE],
            r_max=[MAX_PRESSURE, MAX_PRESSURE, MAX_DRIVE_TORQUE])[0]) - 1)

    def fmpy_loop(clocked):
        slave = FMU3Slave(guid=md.instantiationToken, unzipDirectory=folder,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
        slave.instantiate()
        slave.enterInitializationMode(startTime=0.0)
        slave.exitInitializationMode()
        s = example.fmu_settings(model, DT)

        def step(k):
            p = example.python_control(s, example.fmu_speeds(model, *slave.getFloat64(speeds)))
            if p is None:
                return False
            slave.setFloat64([refs["p_front"]], [p])
            slave.doStep(currentCommunicationPoint=k * DT, communicationStepSize=DT)
        result = timed_steps(step, 10_000, clocked)
        slave.terminate()
        slave.freeInstance()
        return result

    def direct_loop(clocked):
        fmu, s = DirectFmu(folder), example.fmu_settings(model, DT)
        p_ref, p_value = fmu.references("p_front"), (ctypes.c_double * 1)()
        out_refs = fmu.references("vehicle_speed", "front_wheel_speed")
        out = (ctypes.c_double * 2)()

        def step(k):
            fmu.get_float(fmu.instance, out_refs, 2, out, 2)
            p = example.python_control(s, example.fmu_speeds(model, out[0], out[1]))
            if p is None:
                return False
            p_value[0] = p
            fmu.step(p_ref, p_value)
        result = timed_steps(step, 10_000, clocked)
        fmu.free()
        return result

    # the C loop's pressures: the same run without a controller (tests/fmu/test_abs_controller.py)
    recorded = model.plant(SPEED).run(DT, 10_000, control,
                                      ctypes.pointer(example.settings(model, DT))).p_front[:-1].tolist()

    def replay(clocked):
        fmu = DirectFmu(folder)
        ref, value = fmu.references("p_front"), (ctypes.c_double * 1)()

        def step(k):
            value[0] = recorded[k]
            fmu.step(ref, value)
        result = timed_steps(step, len(recorded), clocked)
        fmu.free()
        return result

    return {"C loop (BrakingPlant.run, abs_controller.c)": c_loop,
            "C loop (native Plant.run: no output table)": c_loop_native,
            "FMU replaying the C loop's pressures: ctypes": replay,
            "FMU + Python controller: FMPy": fmpy_loop,
            "FMU + Python controller: ctypes": direct_loop}


def best_of(cases):
    """Per case over ``ROUNDS`` interleaved rounds: the least wall and CPU
    time of a whole run, and the least of the rounds' slowest steps (CPU),
    with the steps of the run."""
    best = {}
    for _ in range(ROUNDS):
        for name, run in cases.items():
            wall, cpu, _, steps = run(clocked=False)
            _, _, worst, clocked_steps = run(clocked=True)
            assert steps == clocked_steps, (name, steps, clocked_steps)  # the same run
            if name in best:
                b = best[name]
                assert steps == b[3], (name, steps, b[3])
                best[name] = (min(wall, b[0]), min(cpu, b[1]), worst and min(worst, b[2]), steps)
            else:
                best[name] = (wall, cpu, worst, steps)
    return best


def report(best, baseline):
    base = best[baseline][1] / best[baseline][3]
    for name, (wall, cpu, worst, steps) in best.items():
        per_step = cpu / steps
        slowest = "" if worst is None else \
            f"; slowest step {worst[0] * 1e6:4.0f} us CPU (k = {worst[1]})"
        print(f"  {name:44s} {per_step * 1e6:5.1f} us/step CPU = {per_step / base:5.3f} x "
              f"({DT / per_step:4.1f} x real time; wall {wall / steps * 1e6:5.1f} us/step; "
              f"{steps} steps){slowest}")


def export_times(folder):
    """Best of 3 exports per version, a new model each (its equilibrium kept
    from the first: per parameter vector) and the same model again."""
    from bikemodels.braking import BrakingModel
    for version in (3, 2):
        new, again = [], []
        for k in range(3):
            start = time.perf_counter()
            model = BrakingModel.for_rider("test_rider", grip=GRIP)
            model.export_fmu(Path(folder) / f"new{k}_fmi{version}.fmu", fmi_version=version,
                             speed=SPEED)
            new.append(time.perf_counter() - start)
            start = time.perf_counter()
            model.export_fmu(Path(folder) / f"again{k}_fmi{version}.fmu", fmi_version=version,
                             speed=SPEED)
            again.append(time.perf_counter() - start)
        size = (Path(folder) / f"new0_fmi{version}.fmu").stat().st_size
        print(f"  FMI {version}: new model {min(new) * 1e3:.0f} ms, same model again "
              f"{min(again) * 1e3:.0f} ms (best of 3; the file {size / 1024:.0f} KiB)")


def main():
    require_installed_package()
    import fmpy
    from bikemodels._native.braking_ebike import CONTROLLER
    from bikemodels.braking import BrakingModel
    banner(f"bench_fmu: the braking FMU (FMI 3) per {DT * 1e3:g} ms step, test rider, "
           f"{GRIP} grip, 20 km/h; fmpy {fmpy.__version__}")
    example = load_example()
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        model = BrakingModel.for_rider("test_rider", grip=GRIP)
        path = model.export_fmu(Path(tmp) / "plant.fmu", speed=SPEED)
        first = time.perf_counter() - start
        folder = fmpy.extract(str(path), str(Path(tmp) / "plant"))
        control = example.build(tmp, CONTROLLER)
        print(f"lock-up run, {LOCKUP_STEPS} steps, no controller (per step, ratio to the "
              f"native Plant.step):")
        report(best_of(lockup_cases(model, folder)), "native Plant.step")
        print("anti-lock stop to 0.5 m/s (per step, ratio to the C loop):")
        report(best_of(controller_cases(model, folder, example, control)),
               "C loop (BrakingPlant.run, abs_controller.c)")
        print(f"export (BrakingModel.export_fmu): the first in the process "
              f"{first * 1e3:.0f} ms (the model made, its static equilibrium solved)")
        export_times(tmp)


if __name__ == "__main__":
    main()
