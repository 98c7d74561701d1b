"""An FMU file from a ``PlantExport``: the archive's contents and its writing::

    modelDescription.xml
    binaries/x86_64-linux/<model>.so     (FMI 3; FMI 2: binaries/linux64/)
    resources/plant.txt                  the export (resources.py)
    sources/                             the C to rebuild the binary: the wrapper,
                                         the fixed-step machinery and the
                                         instruments (bm_sensors.c), the generated
                                         model and its binding; FMI 3 lists them in
                                         sources/buildDescription.xml, FMI 2 in
                                         modelDescription.xml

The binary was compiled at install (setup.py): export needs no compiler. The
FMU is written to a temporary file beside the target and renamed onto it,
so a failed export leaves no file.
"""
from __future__ import annotations

import hashlib
import os
import platform
import sys
import tempfile
import uuid
import zipfile
from importlib import resources as package_files
from pathlib import Path

from ..errors import BikemodelsError, ParameterError
from . import binding, description, resources
from .plant import PlantExport

FMI_VERSIONS = (3, 2)
MACHINERY = ("bm_constrained.c", "bm_constrained.h", "bm_integrate.c", "bm_integrate.h",
             "bm_linalg.h", "bm_sensors.c", "bm_sensors.h")
# the .c files an importer compiles, besides the version's entry points
COMPILED = ("fmu_plant.c", "bm_constrained.c", "bm_integrate.c", "bm_sensors.c")


def check_fmi_version(fmi_version):
    """Refuse an FMI version other than 3 or 2.

    Parameters
    ----------
    fmi_version : {3, 2}
        The FMI version.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``fmi_version``.
    """
    if fmi_version not in FMI_VERSIONS or isinstance(fmi_version, bool):
        raise ParameterError("fmi_version", f"must be 3 or 2, got {fmi_version!r}")


def check_target(path) -> Path:
    """The FMU's path, refused before any computing if it cannot be written.

    Parameters
    ----------
    path : str or os.PathLike
        The FMU file to write.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``path``: a directory, no such folder, or a folder not writable.
    """
    target = Path(os.fspath(path))
    folder = target.parent
    if target.is_dir():
        raise ParameterError("path", f"{target} is a directory, not an FMU file")
    if not folder.is_dir():
        raise ParameterError("path", f"cannot write {target}: no directory {folder}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ParameterError("path", f"cannot write {target}: directory {folder} is not "
                                     "writable")
    return target


def prepare(model: str, path, fmi_version) -> Path:
    """Everything an export of ``model`` to ``path`` needs but the plant, checked
    before its start state is solved: the FMI version, the path, the binary.

    Parameters
    ----------
    model : str
        The generated model's name.
    path : str or os.PathLike
        The FMU file to write.
    fmi_version : {3, 2}
        The FMI version.

    Returns
    -------
    pathlib.Path
        The checked target.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``fmi_version`` or ``path``.
    ~bikemodels.errors.BikemodelsError
        If the platform has no binaries or the model's binary is not built.
    """
    check_fmi_version(fmi_version)
    target = check_target(path)
    platform_folder(fmi_version)
    binary(model)
    return target


def write_fmu(export: PlantExport, path, fmi_version: int = 3) -> Path:
    """Write the FMU of an export, whole or not at all (a temporary file
    beside the target, renamed onto it).

    Parameters
    ----------
    export : PlantExport
        What the FMU carries.
    path : str or os.PathLike
        The FMU file.
    fmi_version : {3, 2}
        The FMI version.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``fmi_version`` or ``path``.
    ~bikemodels.errors.BikemodelsError
        If the binary is missing or the export cannot be described (a unit
        or a variable name).
    """
    target = prepare(export.model, path, fmi_version)
    members = contents(export, fmi_version)
    handle, temporary = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part",
                                         dir=target.parent)
    try:
        with os.fdopen(handle, "wb") as stream, zipfile.ZipFile(stream, "w") as archive:
            for name, data in members:
                info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
                archive.writestr(info, data)
        os.chmod(temporary, 0o644)
        os.replace(temporary, target)
    except BaseException:
        os.unlink(temporary)
        raise
    return target


def contents(export: PlantExport, fmi_version: int) -> list:
    """Every file of the FMU (see the module's layout).

    Parameters
    ----------
    export : PlantExport
        What the FMU carries.
    fmi_version : {3, 2}
        The FMI version.

    Returns
    -------
    list of (str, bytes)
        (name in the archive, content).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If the binary is missing or the export cannot be described.
    """
    model, manifest = export.model, export.manifest
    entry = f"fmi{fmi_version}_entry.c"
    compiled = [entry, COMPILED[0], binding.file_name(manifest), f"{model}.c", *COMPILED[1:]]
    sources = {
        "fmu_plant.c": _c_file("bikemodels.fmu", "c/fmu_plant.c"),
        "fmu_plant.h": _c_file("bikemodels.fmu", "c/fmu_plant.h"),
        entry: _c_file("bikemodels.fmu", f"c/{entry}"),
        binding.file_name(manifest): binding.binding_source(manifest).encode(),
        f"{model}.c": _c_file("bikemodels._generated", f"{model}.c"),
        f"{model}.h": _c_file("bikemodels._generated", f"{model}.h"),
        **{name: _c_file("bikemodels._native", name) for name in MACHINERY},
    }
    token = _token(export, fmi_version)
    plant = resources.plant_text(export, token).encode()
    if fmi_version == 3:
        xml = description.fmi3(export, token)
        sources["buildDescription.xml"] = description.build_description(
            model, compiled, binding.sizes(manifest))
    else:
        xml = description.fmi2(export, token, compiled)
    folder = platform_folder(fmi_version)
    return [("modelDescription.xml", xml),
            (f"binaries/{folder}/{model}.so", binary(model).read_bytes()),
            ("resources/plant.txt", plant),
            *((f"sources/{name}", data) for name, data in sorted(sources.items()))]


def platform_folder(fmi_version: int) -> str:
    """The folder under ``binaries/`` for this platform.

    Parameters
    ----------
    fmi_version : {3, 2}
        The FMI version.

    Returns
    -------
    str
        ``x86_64-linux`` (FMI 3) or ``linux64`` (FMI 2).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        On anything but Linux on x86-64 (the only binaries built).
    """
    machine = platform.machine().lower()
    if sys.platform.startswith("linux") and machine in ("x86_64", "amd64"):
        return "x86_64-linux" if fmi_version == 3 else "linux64"
    raise BikemodelsError(f"FMU export: binaries are built for Linux on x86-64 only, "
                          f"not {sys.platform} on {machine}")


def binary(model: str) -> Path:
    """The FMU binary of a model, compiled at install.

    Parameters
    ----------
    model : str
        The generated model's name.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If it is not built (the message says how to build it).
    """
    path = Path(os.fspath(package_files.files("bikemodels.fmu") / "binaries" / f"{model}.so"))
    if not path.is_file():
        raise BikemodelsError(
            f"FMU export: the binary of {model} is not built ({path}); install the package "
            f"(pip install .), or in a checkout: python setup.py build_ext --inplace with "
            f"fmpy installed (its FMI headers)")
    return path


def _c_file(package: str, name: str) -> bytes:
    return (package_files.files(package) / name).read_bytes()


def _token(export: PlantExport, fmi_version: int) -> str:
    """A GUID from the export's content: the same export gives the same FMU."""
    digest = hashlib.sha256(f"FMI {fmi_version}\n".encode()
                            + resources.plant_text(export, "-").encode()).digest()
    return "{" + str(uuid.UUID(bytes=digest[:16])) + "}"
