"""Importers that share no code with FMPy give the plant's run: the braking FMU
through a lock-up, stepped by ecospy (FMI 3: the ecos engine over fmi4c) and by
libcosimpy (FMI 2: libcosim over the FMI Library), equals BrakingPlant.step on
every output to 1e-12 (both pass doubles through unchanged: the differences
measured are 0.0).

ecospy needs Debian's libtbb12 (the Makefile installs it); libcosimpy's wheel
carries libcosim whole. ecospy prints 'Function "fmi3GetVersion" is not
provided by this FMU.' before its "Loading FMI version 3...": fmi4c's
placeholder, called before the binary is loaded (the binary exports the
function: test_binary.py), and the run is unaffected. The FMI Library logs "Start attribute is required" for
the ``time`` variable of the FMI 2 description: FMI 2.0.4 section 2.2.7 says
the independent variable is a Real *without* a start attribute, so the
message is the library's, and the run is unaffected.
"""
import numpy as np
from ecospy.EcosSimulation import EcosSimulation
from ecospy.EcosSimulationStructure import EcosSimulationStructure
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimEnums import CosimVariableCausality
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from bikemodels.braking.sensors import SensorSpec
from tests.fmu.conftest import DT, SPEED
from tests.fmu.test_runs import plant_outputs, ramp

STEPS = 500  # 0.5 s: the front wheel locks at ~0.3 s
NANOSECONDS = 10**9


def assert_same(importer_rows, plant_rows, names):
    for name in names:
        a = np.array([row[name] for row in importer_rows])
        b = np.array([row[name] for row in plant_rows])
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12), (name, np.abs(a - b).max())


def test_ecospy_fmi3_lockup_equals_the_plant(models, exported):
    path, _ = exported("lockup", 3)
    plant = models["lockup"].plant(SPEED, sensors=SensorSpec())  # the FMU's default instruments
    names = plant_outputs(plant.outputs())
    structure = EcosSimulationStructure()
    structure.add_model("plant", str(path))
    simulation = EcosSimulation(structure=structure, step_size=DT)
    simulation.init()
    fmu_rows, plant_rows = [], []
    for k in range(STEPS):
        simulation.set_real("plant::p_front", ramp(k))
        simulation.step()
        fmu_rows.append({n: simulation.get_real(f"plant::{n}") for n in names})
        plant_rows.append(plant.step(DT, p_front=ramp(k)))
    simulation.terminate()
    simulation.free()
    structure.free()
    assert_same(fmu_rows, plant_rows, names)
    assert plant_rows[-1]["front_wheel_speed"] < 0.01 < 4.0 < plant_rows[-1]["vehicle_speed"]


def libcosim_step(k, step):
    """The k-th communication step libcosim gives doStep: its clock counts
    integer nanoseconds, and it passes t_(k+1) - t_k, each converted to seconds
    (cosim/time.hpp, to_double_duration), which is 1 ms give or take an ulp."""
    return (k + 1) * step / NANOSECONDS - k * step / NANOSECONDS


def test_libcosimpy_fmi2_lockup_equals_the_plant(models, exported):
    log_output_level(CosimLogLevel.WARNING)  # not the FMI Library's parse trace
    path, _ = exported("lockup", 2)
    plant = models["lockup"].plant(SPEED, sensors=SensorSpec())  # the FMU's default instruments
    names = plant_outputs(plant.outputs())
    step = round(DT * NANOSECONDS)
    execution = CosimExecution.from_step_size(step_size=step)
    slave = execution.add_local_slave(CosimLocalSlave(fmu_path=str(path),
                                                      instance_name="plant"))
    variables = {v.name.decode(): v for v in execution.slave_variables(slave)}
    outputs = [n for n, v in variables.items()
               if CosimVariableCausality(v.causality) is CosimVariableCausality.OUTPUT]
    assert set(outputs) == set(names)
    references = [variables[n].reference for n in names]
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    fmu_rows, plant_rows = [], []
    for k in range(STEPS):
        assert override.slave_real_values(slave, [variables["p_front"].reference], [ramp(k)])
        assert execution.step(1)
        fmu_rows.append(dict(zip(names, observer.last_real_values(slave, references))))
        plant_rows.append(plant.step(libcosim_step(k, step), p_front=ramp(k)))
    assert execution.status().current_time == STEPS * step
    assert_same(fmu_rows, plant_rows, names)
    assert plant_rows[-1]["front_wheel_speed"] < 0.01 < 4.0 < plant_rows[-1]["vehicle_speed"]
