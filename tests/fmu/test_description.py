"""modelDescription.xml: valid for FMPy's validation (schema, names, structure, start
values, units), the variables of the plant with the manifest's units and
descriptions, and start values the instance itself reports."""
import zipfile

import fmpy
import pytest
from fmpy.validation import validate_fmu

from bikemodels.braking import SensorSpec
from bikemodels.braking.inputs import MAX_PRESSURE
from bikemodels.braking.sensors import UNITS as SENSOR_READINGS
from bikemodels.braking.signals import DESCRIPTIONS
from bikemodels.fmu.units import fmi_unit
from tests.fmu.slaves import Slave

CASES = [("lockup", 3), ("lockup", 2), ("whipple", 3), ("whipple", 2)]
IDS = [f"{k}-fmi{v}" for k, v in CASES]
CONTROLS = ["rtol", "atol", "substeps", "max_substeps", "jacobian_reuse"]


@pytest.mark.parametrize("key, version", CASES, ids=IDS)
def test_fmpy_validation_finds_no_problem(exported, key, version):
    path, _ = exported(key, version)
    assert validate_fmu(str(path)) == []


@pytest.mark.parametrize("key, version", CASES, ids=IDS)
def test_archive_layout(models, exported, key, version):
    path, _ = exported(key, version)
    model = models[key].native.manifest["model"]
    names = set(zipfile.ZipFile(path).namelist())
    platform = "x86_64-linux" if version == 3 else "linux64"
    sources = {f"sources/{n}" for n in (
        "fmu_plant.c", "fmu_plant.h", f"fmi{version}_entry.c", f"{model}_fmu_binding.c",
        f"{model}.c", f"{model}.h", "bm_integrate.c", "bm_integrate.h", "bm_constrained.c",
        "bm_constrained.h", "bm_linalg.h", "bm_sensors.c", "bm_sensors.h")}
    build = {"sources/buildDescription.xml"} if version == 3 else set()
    assert names == {"modelDescription.xml", f"binaries/{platform}/{model}.so",
                     "resources/plant.txt"} | sources | build
    md = fmpy.read_model_description(str(path))
    compiled = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    assert {f"sources/{n}" for n in compiled} <= sources
    assert f"fmi{version}_entry.c" in compiled and f"{model}.c" in compiled


def variables(path):
    return {v.name: v for v in fmpy.read_model_description(str(path)).modelVariables}


@pytest.mark.parametrize("version", [3, 2])
def test_braking_variables(models, exported, version):
    model = models["lockup"]
    path, _ = exported("lockup", version)
    v = variables(path)
    man = model.native.manifest
    for name in ("p_front", "p_rear"):
        assert (v[name].causality, v[name].unit) == ("input", "Pa")
        assert float(v[name].min) == 0.0 and float(v[name].max) == MAX_PRESSURE
    assert (v["T_drive"].unit, v["T_drive"].min, v["T_drive"].max) == ("N.m", None, None)
    assert v["p_front"].description == "front brake line pressure"
    outputs = [n for n, x in v.items() if x.causality == "output"]
    # every plant output, the instruments' readings last
    assert outputs == [n for n in model.plant(5.0, sensors=SensorSpec()).outputs()
                       if n != "time"]
    assert outputs[-len(SENSOR_READINGS):] == list(SENSOR_READINGS)
    assert all(v[n].description == DESCRIPTIONS[n] for n in outputs)
    assert (v["front_load"].unit, v["pitch_rate"].unit) == ("N", "rad/s")
    for item in man["parameters"]:
        x = v[item["name"]]
        assert x.causality == "parameter" and x.description.startswith(item["meaning"])
        assert x.unit == fmi_unit(item["unit"])
    assert all(v[n].causality == "parameter" for n in CONTROLS)
    # the brakes are off at the start: their parameters may be tuned, the mass,
    # geometry and road (the start state's) may not
    for name in ("mu_pad", "A_piston", "r_brake_F", "r_brake_R"):
        assert v[name].variability == "tunable", name
    for name in ("g", "slope", "R0"):
        assert v[name].variability == "fixed", name


@pytest.mark.parametrize("version", [3, 2])
def test_whipple_variables(models, exported, version):
    bike = models["whipple"]
    path, _ = exported("whipple", version)
    v = variables(path)
    assert [n for n, x in v.items() if x.causality == "input"] == ["T_roll", "T_steer", "T_R"]
    assert all(v[n].unit == "N.m" for n in ("T_roll", "T_steer", "T_R"))
    outputs = [n for n, x in v.items() if x.causality == "output"]
    assert outputs[:len(bike.state_names)] == bike.state_names
    assert {"rear_normal_force", "front_normal_force", "pitch"} <= set(outputs)
    assert (v["roll"].unit, v["u_roll"].unit, v["rear_normal_force"].unit) == ("rad", "rad/s",
                                                                              "N")
    params = [n for n, x in v.items() if x.causality == "parameter"]
    assert params == [item["name"] for item in bike.native.manifest["parameters"]] + CONTROLS
    assert float(v["rcR"].start) == 0.3 and v["rcR"].variability == "fixed"


@pytest.mark.parametrize("key, version", CASES, ids=IDS)
def test_start_values_are_the_instances(exported, key, version):
    # modelDescription.xml and resources/plant.txt agree: what the XML says
    # an instance starts with is what it reports
    _, folder = exported(key, version)
    fmu = Slave(folder)
    starts = {n: x.start for n, x in fmu.variables.items() if x.start is not None}
    assert len(starts) > 30
    got = fmu.get(*starts)
    for name, start in starts.items():
        assert got[name] == float(start), name
    fmu.fmu.freeInstance()
