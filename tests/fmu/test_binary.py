"""The FMU binary: built at install, carried as is, needing libc and libm only and
exporting exactly the FMI functions (every one of fmi3Functions.h, which FMPy
loads; FMI 2's common and co-simulation ones), nothing of the machinery behind
them (no DP5, no CVODE, no Python)."""
import re
import zipfile
from importlib import resources
from pathlib import Path

import fmpy
import pytest

from tests.fmu.elf import dynamic_section, exported_functions

HEADERS = Path(fmpy.__file__).parent / "c-code"


def declared(header, prefix):
    return set(re.findall(rf"{prefix}_Export\s+\w+TYPE\s+(\w+);", (HEADERS / header).read_text()))


def fmi_functions():
    fmi2 = (HEADERS / "fmi2Functions.h").read_text()
    # (the declarations: the last of the header's two sections of each name)
    model_exchange = fmi2.rsplit("Functions for FMI2 for Model Exchange", 1)[1].split(
        "Functions for FMI2 for Co-Simulation")[0]
    fmi2_me = set(re.findall(r"FMI2_Export\s+\w+TYPE\s+(\w+);", model_exchange))
    return declared("fmi3Functions.h", "FMI3") | (declared("fmi2Functions.h", "FMI2") - fmi2_me)


@pytest.fixture(params=[("lockup", 3), ("lockup", 2), ("whipple", 3), ("whipple", 2)],
                ids=lambda p: f"{p[0]}-fmi{p[1]}")
def binary(request, exported, tmp_path):
    key, version = request.param
    path, _ = exported(key, version)
    with zipfile.ZipFile(path) as archive:
        names = [n for n in archive.namelist() if n.startswith("binaries/")]
        assert len(names) == 1
        target = tmp_path / Path(names[0]).name
        target.write_bytes(archive.read(names[0]))
    return target, ("x86_64-linux" if version == 3 else "linux64") in names[0]


def test_the_binary_needs_libc_and_libm_only(binary):
    path, in_its_platform_folder = binary
    assert in_its_platform_folder
    section = dynamic_section(path)
    assert sorted(section["needed"]) == ["libc.so.6", "libm.so.6"]
    assert section["run paths"] == []


def test_the_binary_exports_the_fmi_functions_and_nothing_else(binary):
    path, _ = binary
    expected = fmi_functions()
    assert len(declared("fmi3Functions.h", "FMI3")) == 75  # the header as read
    assert exported_functions(path) == expected


def test_the_fmu_carries_the_installed_binary(binary):
    path, _ = binary
    installed = resources.files("bikemodels.fmu") / "binaries" / path.name
    assert path.read_bytes() == installed.read_bytes()
