"""doStep allocates nothing: a C host counts the FMU binary's malloc, calloc and
realloc calls (its own definitions interpose the C library's) while it steps
the lock-up input; everything is allocated at instantiation."""
import shutil
import subprocess

import fmpy
import pytest

HOST = r"""
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include "fmi3Functions.h"

static long allocations;
static void *(*real_malloc)(size_t), *(*real_calloc)(size_t, size_t),
            *(*real_realloc)(void *, size_t);
static char early[1 << 16];  /* dlsym itself may calloc before real_calloc is known */
static size_t early_used;

void *malloc(size_t n)
{
    if (!real_malloc) real_malloc = dlsym(RTLD_NEXT, "malloc");
    allocations++;
    return real_malloc(n);
}

void *calloc(size_t a, size_t b)
{
    if (!real_calloc) {
        void *p = early + early_used;
        early_used += (a * b + 15) & ~(size_t)15;
        return p;
    }
    allocations++;
    return real_calloc(a, b);
}

void *realloc(void *p, size_t n)
{
    if (!real_realloc) real_realloc = dlsym(RTLD_NEXT, "realloc");
    allocations++;
    return real_realloc(p, n);
}

__attribute__((constructor)) static void find_calloc(void)
{
    real_calloc = dlsym(RTLD_NEXT, "calloc");
}

static void log_message(fmi3InstanceEnvironment e, fmi3Status s, fmi3String c, fmi3String m)
{
    (void)e; (void)s; (void)c;
    fprintf(stderr, "%s\n", m);
}

int main(int argc, char **argv)
{
    void *lib = dlopen(argv[1], RTLD_NOW);
    if (!lib) return 2;
    fmi3InstantiateCoSimulationTYPE *instantiate = dlsym(lib, "fmi3InstantiateCoSimulation");
    fmi3EnterInitializationModeTYPE *enter = dlsym(lib, "fmi3EnterInitializationMode");
    fmi3ExitInitializationModeTYPE *leave = dlsym(lib, "fmi3ExitInitializationMode");
    fmi3SetFloat64TYPE *set = dlsym(lib, "fmi3SetFloat64");
    fmi3GetFloat64TYPE *get = dlsym(lib, "fmi3GetFloat64");
    fmi3DoStepTYPE *step = dlsym(lib, "fmi3DoStep");
    long before = allocations;
    fmi3Instance fmu = instantiate("host", argv[2], argv[3], 0, 0, 0, 0, NULL, 0, NULL,
                                   log_message, NULL);
    if (!fmu || enter(fmu, 0, 0.0, 0.0, 0, 0.0) || leave(fmu)) return 3;
    const long at_instantiation = allocations - before;
    const fmi3ValueReference p_front = (fmi3ValueReference)atoi(argv[4]), speed = p_front + 3;
    double t = 0.0, v = 0.0, last;
    fmi3Boolean event, terminate, early_return;
    before = allocations;
    for (int k = 0; k < 500; k++) {
        double p = k * 1e-3 * 1500e5 < 100e5 ? k * 1e-3 * 1500e5 : 100e5;
        if (set(fmu, &p_front, 1, &p, 1) || step(fmu, t, 1e-3, 1, &event, &terminate,
                                                 &early_return, &last)
            || get(fmu, &speed, 1, &v, 1))
            return 4;
        t += 1e-3;
    }
    printf("%ld %ld %.17g\n", at_instantiation, allocations - before, v);
    return 0;
}
"""


def test_stepping_allocates_nothing(exported, tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler for the host program")
    path, folder = exported("lockup", 3)
    source = tmp_path / "host.c"
    source.write_text(HOST)
    headers = fmpy.__path__[0] + "/c-code"
    subprocess.run([cc, "-O2", "-rdynamic", f"-I{headers}", str(source), "-ldl", "-o",
                    str(tmp_path / "host")], check=True)
    md = fmpy.read_model_description(str(path))
    p_front = next(v.valueReference for v in md.modelVariables if v.name == "p_front")
    speeds = [v.name for v in md.modelVariables if v.valueReference == p_front + 3]
    assert speeds == ["vehicle_speed"]  # the host reads this one
    binary = f"{folder}/binaries/x86_64-linux/{md.coSimulation.modelIdentifier}.so"
    out = subprocess.run([str(tmp_path / "host"), binary, md.instantiationToken,
                          f"{folder}/resources/", str(p_front)], capture_output=True,
                         text=True, check=True)
    at_instantiation, while_stepping, speed = out.stdout.split()
    assert int(at_instantiation) > 10  # the counter sees the FMU's allocations
    assert int(while_stepping) == 0
    assert 4.0 < float(speed) < 5.5  # it stepped: braked from 5.56 m/s, front wheel locked
