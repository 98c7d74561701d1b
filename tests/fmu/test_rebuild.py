"""The FMU's sources/ rebuild its binary: compiled by FMPy's build step (CMake, a
Release build with the importer's own FMI headers), the FMU gives the same run
as with the binary built at install, and the rebuilt binary needs libc and
libm only (FMPy ignores buildDescription.xml's <Library name="m"/>: -lm is
given to CMake as a standard library, which it links after the objects; as a
linker flag, before them, a linker that drops unneeded libraries drops it).
A CMake build per case: marked slow, run once in CI (`make test-slow`)."""
import os
import shutil
import sys
from pathlib import Path

import pytest

from tests.fmu.conftest import BAR, DT
from tests.fmu.elf import dynamic_section
from tests.fmu.slaves import Slave

fmpy_build = pytest.importorskip("fmpy.build")
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cmake_on_path():
    cmake = shutil.which("cmake") or shutil.which("cmake", path=str(Path(sys.executable).parent))
    if cmake is None:
        pytest.skip("no cmake (pip install cmake): FMPy builds with it")
    saved = os.environ["PATH"]
    os.environ["PATH"] = os.pathsep.join([str(Path(cmake).parent), saved])
    yield
    os.environ["PATH"] = saved


def ramp(k):
    return min(k * DT * 1500 * BAR, 100 * BAR)


@pytest.mark.parametrize("key, version", [("lockup", 3), ("lockup", 2), ("whipple", 3)])
def test_rebuilt_from_sources_it_runs_the_same(exported, tmp_path, cmake_on_path, key,
                                                version):
    _, folder = exported(key, version)
    rebuilt = tmp_path / "rebuilt"
    shutil.copytree(folder, rebuilt)
    shutil.rmtree(rebuilt / "binaries")
    (tmp_path / "build").mkdir()
    fmpy_build.build_platform_binary(
        rebuilt, build_dir=tmp_path / "build",
        cmake_options={"CMAKE_C_STANDARD_LIBRARIES:STRING": "-lm"})
    binary = next((rebuilt / "binaries").rglob("*.so"))
    assert sorted(dynamic_section(binary)["needed"]) == ["libc.so.6", "libm.so.6"]
    installed, built = Slave(folder).initialize(), Slave(rebuilt).initialize()
    inputs = (lambda k: {"p_front": ramp(k)}) if key == "lockup" else (
        lambda k: {"T_steer": 1.0 if k < 100 else 0.0})
    for k in range(300):
        assert built.step(DT, **inputs(k)) == installed.step(DT, **inputs(k))  # every bit
    installed.free()
    built.free()
