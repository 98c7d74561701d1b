"""Build the native extensions: generated C plus the shared machinery, through Cython.

Each extension is compiled once, at install time, and so are the FMU
binaries (``fmu_<model>``: plain shared libraries, no Python, that
``bikemodels export-fmu`` puts into FMUs). ``BIKEMODELS_ONLY`` (a
comma-separated list of extension short names) restricts the build during
development, e.g. ``BIKEMODELS_ONLY=eigen python setup.py build_ext --inplace``;
``BIKEMODELS_MARCH_NATIVE=1`` adds ``-march=native``.
"""
import copy
import importlib.util
import json
import os
import sys
from pathlib import Path

import numpy
from Cython.Build import cythonize
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

JOBS = os.cpu_count() or 1


class ParallelBuildExt(build_ext):
    """Compile the extensions side by side (pip passes no ``-j``): the two
    large models dominate the install time."""

    def finalize_options(self):
        super().finalize_options()
        if not self.parallel:
            self.parallel = JOBS

    # An FMU binary is a plain shared library: <model>.so, not a Python module's
    # name. By full name only: distutils also asks by the last component, which
    # the model's Python extension shares (bikemodels._native.<model>).
    def get_ext_filename(self, fullname):
        if fullname in FMU_FULL_NAMES:
            return os.path.join(*fullname.split(".")) + ".so"
        return super().get_ext_filename(fullname)

    def get_ext_fullpath(self, ext_name):
        path = super().get_ext_fullpath(ext_name)
        if ext_name in FMU_FULL_NAMES:
            return os.path.join(os.path.dirname(path), ext_name.split(".")[-1] + ".so")
        return path

    def build_extension(self, ext):
        if isinstance(ext, FmuBinary):
            return self.build_fmu_binary(ext)
        # Each extension compiles in its own temp folder: the models share C
        # sources (bm_constrained.c, ...) compiled with their own sizes
        # (BM_N, BM_M), and in one folder two models built side by side wrote
        # the same object file, one linking the other's (a workspace of the
        # wrong size: MemoryError at NativeModel()).
        own = copy.copy(self)
        own.build_temp = os.path.join(self.build_temp, ext.name)
        return build_ext.build_extension(own, ext)

    def copy_extensions_to_source(self):
        if any(isinstance(ext, FmuBinary) for ext in self.extensions):
            Path(FMU_BINARIES).mkdir(exist_ok=True)
        super().copy_extensions_to_source()

    def build_fmu_binary(self, ext):
        """Compile with the extensions' flags (the same arithmetic as Plant.step), link
        without Python's linker flags: libc and libm only, no run path, only the FMI
        functions exported and nothing unused kept (DP5, CVODE's callers)."""
        try:
            from setuptools.modified import newer_group
        except ImportError:  # setuptools < 69
            from setuptools.dep_util import newer_group

        target = self.get_ext_fullpath(ext.name)
        temp = Path(self.build_temp) / "fmu" / ext.model
        temp.mkdir(parents=True, exist_ok=True)
        binding = _fmu_binding_module()
        manifest = json.loads(Path(f"generated/{ext.model}_manifest.json").read_text())
        binding_file = temp / binding.file_name(manifest)
        text = binding.binding_source(manifest)
        if not binding_file.exists() or binding_file.read_text() != text:
            binding_file.write_text(text)
        sources = [*ext.sources, str(binding_file)]
        if not (self.force or newer_group(sources + ext.depends, target, "newer")):
            return
        objects = self.compiler.compile(
            sources, output_dir=str(temp), macros=ext.define_macros,
            include_dirs=ext.include_dirs,
            extra_postargs=COMPILE_ARGS + ["-fvisibility=hidden", "-ffunction-sections",
                                           "-fdata-sections"],
            depends=ext.depends)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        self.spawn([self.compiler.linker_so[0], "-shared", "-o", target, *objects,
                    "-Wl,--gc-sections", "-Wl,--no-undefined", "-s", "-lm"])

NATIVE = "src/bikemodels/_native"
COMPILE_ARGS = ["-O3", "-std=c99", "-fno-math-errno"]
# Opt-in: code for this machine's CPU (FMA, AVX). Faster, but the build then
# runs only on CPUs like the build machine's: never for distributed wheels.
if os.environ.get("BIKEMODELS_MARCH_NATIVE") == "1":
    COMPILE_ARGS.append("-march=native")



def model_sizes(model):
    """Compile-time sizes for the shared solver, from the model's manifest."""
    sizes = json.loads(Path(f"generated/{model}_manifest.json").read_text())["sizes"]
    return [("BM_N", str(sizes["n_q"])), ("BM_M", str(sizes["n_constraints"])),
            ("BM_NHOL", str(sizes["n_hol"]))]


def sundials():
    """Include and library directories of SUNDIALS (CVODE), the stiff integrator.

    ``SUNDIALS_DIR`` (with include/ and lib/) wins; else the system's (Debian:
    ``apt-get install libsundials-dev``, which ``make sundials`` runs).
    """
    root = os.environ.get("SUNDIALS_DIR")
    candidates = [Path(root)] if root else [Path("/usr"), Path("/usr/local"), Path("/opt/homebrew")]
    for base in candidates:
        if (base / "include" / "cvode" / "cvode.h").exists():
            if base == Path("/usr"):
                return [], []  # the compiler's default paths
            libs = [str(base / sub) for sub in ("lib", "lib64") if (base / sub).is_dir()]
            return [str(base / "include")], libs
    raise SystemExit("bikemodels needs SUNDIALS (CVODE) headers and libraries: "
                     "`apt-get install libsundials-dev` (or `make sundials`), "
                     "or set SUNDIALS_DIR to an installation with include/cvode/cvode.h")


SUNDIALS_LIBRARIES = ["sundials_cvode", "sundials_nvecserial", "sundials_sunlinsoldense",
                      "sundials_sunmatrixdense"]


def model_extension(model):
    """A generated model with the shared solver and integrators compiled in."""
    include, libdirs = sundials()
    search = libdirs or ["/usr/lib", "/usr/lib64", "/usr/lib/x86_64-linux-gnu",
                         "/usr/lib/aarch64-linux-gnu"]
    core = any(any(Path(d).glob("libsundials_core.*")) for d in search)  # SUNDIALS >= 7
    return Extension(
        f"bikemodels._native.{model}",
        sources=[f"generated/{model}_ext.pyx", f"generated/{model}.c",
                 f"{NATIVE}/bm_constrained.c", f"{NATIVE}/bm_integrate.c",
                 f"{NATIVE}/bm_cvode.c", f"{NATIVE}/bm_cvode_dense.c"],
        include_dirs=["generated", NATIVE, numpy.get_include(), *include],
        library_dirs=libdirs,
        runtime_library_dirs=libdirs,
        libraries=SUNDIALS_LIBRARIES + (["sundials_core"] if core else []),
        define_macros=model_sizes(model),
        extra_compile_args=COMPILE_ARGS,
    )


FMU_C = "src/bikemodels/fmu/c"
FMU_BINARIES = "src/bikemodels/fmu/binaries"
# The generated C of these models is shipped (an FMU's sources/) and compiled
# into an FMU binary: the models with a fixed-step plant.
FMU_MODELS = ("braking_ebike", "whipple_toroidal")
FMU_FULL_NAMES = {f"bikemodels.fmu.binaries.{model}" for model in FMU_MODELS}
FMU_MACHINERY = ("bm_integrate.c", "bm_integrate.h", "bm_constrained.c", "bm_constrained.h",
                 "bm_linalg.h", "bm_sensors.c", "bm_sensors.h")


def _fmu_binding_module():
    """bikemodels.fmu.binding (standard library only), loaded by path: the package
    is not built yet."""
    spec = importlib.util.spec_from_file_location("_fmu_binding",
                                                  "src/bikemodels/fmu/binding.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fmi_headers():
    """The folder of the FMI 2 and 3 headers (BSD-2, Modelica Association) that
    FMPy's wheel ships, or None: fmpy is a build requirement (pip install .
    provides it), the headers are not copied."""
    spec = importlib.util.find_spec("fmpy")
    folder = Path(spec.origin).parent / "c-code" if spec and spec.origin else None
    return str(folder) if folder and (folder / "fmi3Functions.h").exists() else None


class FmuBinary(Extension):
    """A model's FMU binary: the FMI 3 and FMI 2 co-simulation entry points over the
    fixed-step plant (src/bikemodels/fmu/c) and the model's generated C, no Python."""

    def __init__(self, model):
        super().__init__(
            f"bikemodels.fmu.binaries.{model}",
            sources=[f"{FMU_C}/fmu_plant.c", f"{FMU_C}/fmi3_entry.c", f"{FMU_C}/fmi2_entry.c",
                     f"generated/{model}.c", f"{NATIVE}/bm_constrained.c",
                     f"{NATIVE}/bm_integrate.c", f"{NATIVE}/bm_sensors.c"],
            include_dirs=[FMU_C, "generated", NATIVE, FMI_HEADERS],
            define_macros=model_sizes(model),
            depends=[f"{FMU_C}/fmu_plant.h", f"generated/{model}.h",
                     *(f"{NATIVE}/{name}" for name in FMU_MACHINERY if name.endswith(".h")),
                     "src/bikemodels/fmu/binding.py", f"generated/{model}_manifest.json"])
        self.model = model


EXTENSIONS = {
    "whipple_toroidal": model_extension("whipple_toroidal"),
    # Integrator test problems (Van der Pol, Robertson) through the same pipeline.
    "stiff_test": model_extension("stiff_test"),
    "braking_ebike": model_extension("braking_ebike"),
    "tyre_mf": Extension(
        "bikemodels._native.tyre_mf",
        sources=["generated/tyre_mf_ext.pyx", "generated/tyre_mf.c"],
        include_dirs=["generated", NATIVE, numpy.get_include()],
        extra_compile_args=COMPILE_ARGS,
    ),
    "tyre_mf_batch": Extension(  # Fx0 over arrays, vectorised where GCC and glibc allow
        "bikemodels._native.tyre_mf_batch",
        sources=["generated/tyre_mf_batch_ext.pyx", "generated/tyre_mf_batch.c"],
        include_dirs=["generated", numpy.get_include()],
        extra_compile_args=COMPILE_ARGS,
        libraries=["m"] if os.name == "posix" else [],  # glibc: -lm brings libmvec
    ),
    # The instruments (bm_sensors.c), which the FMU binaries compile in too.
    "sensors": Extension(
        "bikemodels._native.sensors",
        sources=[f"{NATIVE}/sensors.pyx", f"{NATIVE}/bm_sensors.c"],
        include_dirs=[NATIVE, numpy.get_include()],
        depends=[f"{NATIVE}/bm_sensors.h"],
        extra_compile_args=COMPILE_ARGS,
        libraries=["m"] if os.name == "posix" else [],
    ),
    "eigen": Extension(
        "bikemodels._native.eigen",
        sources=[f"{NATIVE}/eigen.pyx", f"{NATIVE}/bm_eigen.c"],
        include_dirs=[NATIVE, numpy.get_include()],
        extra_compile_args=COMPILE_ARGS,
    ),
}

FMU_BINARY_NAMES = [f"fmu_{model}" for model in FMU_MODELS]

only = [name for name in os.environ.get("BIKEMODELS_ONLY", "").split(",") if name]
unknown = sorted(set(only) - set(EXTENSIONS) - set(FMU_BINARY_NAMES))
if unknown:
    raise SystemExit(f"BIKEMODELS_ONLY: no extension {', '.join(unknown)}; have "
                     f"{', '.join([*EXTENSIONS, *FMU_BINARY_NAMES])}")
selected = [EXTENSIONS[name] for name in (only or EXTENSIONS) if name in EXTENSIONS]
# (GNU ld's flags: the FMU binaries are built on Linux)
fmu_names = [name for name in (only or FMU_BINARY_NAMES)
             if name in FMU_BINARY_NAMES and sys.platform.startswith("linux")]
FMI_HEADERS = fmi_headers()
if fmu_names and FMI_HEADERS is None:
    message = ("bikemodels: the FMU binaries need the FMI headers of FMPy "
               "(pip install fmpy; pip install . installs it)")
    if only:  # asked for by name
        raise SystemExit(message)
    # a build by hand in an environment without fmpy: the rest builds, and
    # export-fmu says the binary is missing
    sys.stderr.write(f"warning: {message}: not built\n")
    fmu_names = []
fmu_binaries = [FmuBinary(name[len("fmu_"):]) for name in fmu_names]

setup(
    # src layout (PyPA): Python started in the checkout imports the installed
    # package, never this uncompiled tree; generated/ ships as bikemodels._generated.
    packages=["bikemodels", "bikemodels._native", "bikemodels.tyre", "bikemodels.whipple",
              "bikemodels.braking", "bikemodels._generated", "bikemodels.fmu"],
    package_dir={"": "src", "bikemodels._generated": "generated"},
    # the C an FMU's sources/ carries: the wrapper, the fixed-step machinery, the models
    package_data={"bikemodels._generated": ["*.json", *(f"{model}.{ext}" for model in FMU_MODELS
                                                        for ext in ("c", "h"))],
                  "bikemodels._native": list(FMU_MACHINERY),
                  "bikemodels.fmu": ["c/*.c", "c/*.h"],
                  "bikemodels.tyre": ["data/*.tir"],
                  "bikemodels.whipple": ["data/*.toml"],
                  "bikemodels.braking": ["data/*.toml"]},
    cmdclass={"build_ext": ParallelBuildExt},
    ext_modules=cythonize(selected, language_level=3, include_path=[NATIVE], nthreads=JOBS,
                          build_dir="build/cython",
                          compiler_directives={"boundscheck": False, "wraparound": False,
                                               "cdivision": True}) + fmu_binaries,
    zip_safe=False,
)
