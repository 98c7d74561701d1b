"""Step an FMU with FMPy alone: run by tests/fmu/test_fresh_environment.py with
the Python of a new virtual environment that holds FMPy and numpy only.

    python fresh_environment_run.py PLANT.fmu INPUTS.npy DT OUT.npz

INPUTS.npy: the front brake pressure of each step [Pa]; OUT.npz: ``names``
(the FMU's outputs) and ``values`` (one row per step, after it). Exits with a
message if bikemodels, scipy or pandas can be imported: the environment would
not be the one this checks.
"""
import importlib.util
import sys
import tempfile

import fmpy
import numpy as np
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave


def main(fmu, inputs, dt, out):
    present = [m for m in ("bikemodels", "scipy", "pandas") if importlib.util.find_spec(m)]
    if present:
        sys.exit(f"not a fresh environment: {', '.join(present)} importable")
    md = fmpy.read_model_description(fmu)
    version = int(md.fmiVersion[0])
    refs = {v.name: v.valueReference for v in md.modelVariables}
    names = [v.name for v in md.modelVariables if v.causality == "output"]
    outputs = [refs[n] for n in names]
    with tempfile.TemporaryDirectory() as folder:
        common = dict(unzipDirectory=fmpy.extract(fmu, folder), instanceName="plant",
                      modelIdentifier=md.coSimulation.modelIdentifier)
        if version == 3:
            slave = FMU3Slave(guid=md.instantiationToken, **common)
            slave.instantiate()
            slave.enterInitializationMode(startTime=0.0)
            set_float, get_float = slave.setFloat64, slave.getFloat64
        else:
            slave = FMU2Slave(guid=md.guid, **common)
            slave.instantiate()
            slave.setupExperiment(startTime=0.0)
            slave.enterInitializationMode()
            set_float, get_float = slave.setReal, slave.getReal
        slave.exitInitializationMode()
        rows, t = [], 0.0
        for p in np.load(inputs):
            set_float([refs["p_front"]], [float(p)])
            slave.doStep(t, dt)
            t += dt
            rows.append(get_float(outputs))
        slave.terminate()
        slave.freeInstance()
    np.savez(out, names=np.array(names), values=np.array(rows))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4])
