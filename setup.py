"""Build the native extensions: generated C plus the shared machinery, through Cython.

Each extension is compiled once, at install time. ``BIKEMODELS_ONLY`` (a
comma-separated list of extension short names) restricts the build during
development, e.g. ``BIKEMODELS_ONLY=eigen python setup.py build_ext --inplace``;
``BIKEMODELS_MARCH_NATIVE=1`` adds ``-march=native``.
"""
import json
import os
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
    "eigen": Extension(
        "bikemodels._native.eigen",
        sources=[f"{NATIVE}/eigen.pyx", f"{NATIVE}/bm_eigen.c"],
        include_dirs=[NATIVE, numpy.get_include()],
        extra_compile_args=COMPILE_ARGS,
    ),
}

only = [name for name in os.environ.get("BIKEMODELS_ONLY", "").split(",") if name]
selected = [EXTENSIONS[name] for name in (only or EXTENSIONS)]

setup(
    # src layout (PyPA): Python started in the checkout imports the installed
    # package, never this uncompiled tree; generated/ ships as bikemodels._generated.
    packages=["bikemodels", "bikemodels._native", "bikemodels.tyre", "bikemodels.whipple",
              "bikemodels.braking", "bikemodels._generated"],
    package_dir={"": "src", "bikemodels._generated": "generated"},
    package_data={"bikemodels._generated": ["*.json"], "bikemodels.tyre": ["data/*.tir"],
                  "bikemodels.whipple": ["data/*.toml"],
                  "bikemodels.braking": ["data/*.toml"]},
    cmdclass={"build_ext": ParallelBuildExt},
    ext_modules=cythonize(selected, language_level=3, include_path=[NATIVE], nthreads=JOBS,
                          build_dir="build/cython",
                          compiler_directives={"boundscheck": False, "wraparound": False,
                                               "cdivision": True}),
    zip_safe=False,
)
