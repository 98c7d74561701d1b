"""The FMU runs where bikemodels is not: in a new virtual environment that holds
FMPy and numpy only (and what they require), FMPy steps the braking FMU through
a lock-up, FMI 3 and FMI 2, and every output equals BrakingPlant.step computed
here to 1e-12.

The environment is made offline: ``python -m venv --without-pip``, then each
installed distribution of FMPy's and numpy's requirement closure (read from
their metadata, as pip resolves it) is linked into its site-packages, top-level
entry by entry, its .dist-info included. That is the layout a pip install of
the same wheels gives, without an index to download them from.
"""
import importlib.metadata
import re
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import numpy as np
import pytest
from packaging.requirements import Requirement

from bikemodels.braking.sensors import SensorSpec
from tests.fmu.conftest import DT, SPEED
from tests.fmu.test_runs import plant_outputs, ramp

RUN = Path(__file__).with_name("fresh_environment_run.py")
STEPS = 500  # 0.5 s: the front wheel locks at ~0.3 s


def requirement_closure(*names) -> dict:
    """{normalised name: distribution} of ``names`` and everything they
    require when installed without extras."""
    found, todo = {}, list(names)
    while todo:
        name = re.sub(r"[-_.]+", "-", todo.pop()).lower()
        if name in found:
            continue
        found[name] = dist = importlib.metadata.distribution(name)
        for text in dist.requires or []:
            requirement = Requirement(text)
            if requirement.marker is None or requirement.marker.evaluate({"extra": ""}):
                todo.append(requirement.name)
    return found


@pytest.fixture(scope="module")
def fresh_python(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("fresh_venv")
    venv.create(folder, with_pip=False)
    site = Path(sysconfig.get_path("purelib", scheme="venv",
                                   vars={"base": str(folder), "platbase": str(folder)}))
    for name, dist in requirement_closure("fmpy", "numpy").items():
        assert dist.files, f"{name} is installed without a RECORD: its files are unknown"
        for top in {f.parts[0] for f in dist.files if f.parts[0] != ".."}:
            link = site / top
            if not link.exists():
                link.symlink_to(Path(dist.locate_file(top)))
    return folder / "bin" / "python"


def test_the_environment_has_no_bikemodels(fresh_python):
    probe = ("import importlib.util as u, sys; print(sys.prefix); "
             "print(*(bool(u.find_spec(m)) for m in ('fmpy', 'numpy', 'bikemodels', 'scipy')))")
    prefix, found = subprocess.run([fresh_python, "-I", "-c", probe], capture_output=True,
                                   text=True, check=True).stdout.splitlines()
    assert Path(prefix) == fresh_python.parents[1] != Path(sys.prefix)
    assert found.split() == ["True", "True", "False", "False"]


@pytest.mark.parametrize("version", [3, 2])
def test_fmpy_alone_steps_the_fmu_as_the_plant(models, exported, fresh_python, tmp_path,
                                               version):
    path, _ = exported("lockup", version)
    pressures = np.array([ramp(k) for k in range(STEPS)])
    np.save(tmp_path / "inputs.npy", pressures)
    result = subprocess.run([fresh_python, "-I", RUN, path, tmp_path / "inputs.npy", repr(DT),
                             tmp_path / "out.npz"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    out = np.load(tmp_path / "out.npz")
    names, values = list(out["names"]), out["values"]
    plant = models["lockup"].plant(SPEED, sensors=SensorSpec())  # the FMU's default instruments
    rows = [plant.step(DT, p_front=p) for p in pressures]
    assert set(names) == set(plant_outputs(rows[0]))
    for j, name in enumerate(names):
        expected = np.array([row[name] for row in rows])
        assert np.allclose(values[:, j], expected, rtol=1e-12, atol=1e-12), name
    assert rows[-1]["front_wheel_speed"] < 0.01 < 4.0 < rows[-1]["vehicle_speed"]
