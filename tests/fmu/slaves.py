"""Stepping an exported FMU by hand with FMPy's FMU3Slave / FMU2Slave (FMI 3 / 2):
variables by name, one communication step at a time, the FMU's log kept."""
import fmpy
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, defaultCallbacks, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE)
from fmpy.fmi3 import FMU3Slave


class Slave:
    """One instance of an extracted FMU (``unzipped``: its folder)."""

    def __init__(self, unzipped, name="plant"):
        md = fmpy.read_model_description(unzipped)
        self.description = md
        self.version = int(md.fmiVersion[0])
        self.variables = {v.name: v for v in md.modelVariables}
        self.outputs = [v.name for v in md.modelVariables if v.causality == "output"]
        self.log = []
        common = dict(unzipDirectory=unzipped, instanceName=name,
                      modelIdentifier=md.coSimulation.modelIdentifier)
        if self.version == 3:
            self.fmu = FMU3Slave(guid=md.instantiationToken, **common)
            self._logger = lambda env, status, category, message: self.log.append(
                message.decode())
            self.fmu.instantiate(logMessage=self._logger)
        else:
            self.fmu = FMU2Slave(guid=md.guid, **common)
            self._callbacks = fmi2CallbackFunctions()
            self._callbacks.logger = fmi2CallbackLoggerTYPE(
                lambda env, instance, status, category, message: self.log.append(
                    message.decode()))
            self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
            self._callbacks.freeMemory = defaultCallbacks.freeMemory
            self.fmu.instantiate(callbacks=self._callbacks)
        self.t = 0.0

    def initialize(self, **values):
        """Initialization mode at t = 0, with ``values`` set there."""
        if self.version == 3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        self.set(**values)
        self.fmu.exitInitializationMode()
        return self

    def _typed(self, names):
        floats = [n for n in names if self.variables[n].type in ("Float64", "Real")]
        return floats, [n for n in names if n not in floats]

    def set(self, **values):
        floats, ints = self._typed(list(values))
        f = self.fmu
        if floats:
            (f.setFloat64 if self.version == 3 else f.setReal)(
                [self.variables[n].valueReference for n in floats], [values[n] for n in floats])
        if ints:
            (f.setInt32 if self.version == 3 else f.setInteger)(
                [self.variables[n].valueReference for n in ints], [values[n] for n in ints])

    def get(self, *names) -> dict:
        floats, ints = self._typed(names)
        f, out = self.fmu, {}
        if floats:
            values = (f.getFloat64 if self.version == 3 else f.getReal)(
                [self.variables[n].valueReference for n in floats])
            out.update(zip(floats, values))
        if ints:
            values = (f.getInt32 if self.version == 3 else f.getInteger)(
                [self.variables[n].valueReference for n in ints])
            out.update(zip(ints, values))
        return out

    def step(self, h, **inputs) -> dict:
        """Set the inputs, one doStep of h; the outputs after it."""
        self.set(**inputs)
        self.fmu.doStep(self.t, h)
        self.t += h
        return self.get(*self.outputs)

    def refused(self, call, *args) -> str:
        """The call fails (an FMI error) and logs: its message."""
        before = len(self.log)
        with pytest.raises(FMICallException):
            call(*args)
        assert len(self.log) > before, "no message in the FMU's log"
        return " ".join(self.log[before:])

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
