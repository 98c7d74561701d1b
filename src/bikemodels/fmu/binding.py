"""The C binding of a generated model for the FMU wrapper (c/fmu_plant.h).

The binding names the model's generated functions and fills its ``bm_model``
descriptor from the generated header's sizes, as the Cython shim does for the
extension. It is written from the model's manifest: by setup.py when it
compiles the FMU binary at install, and into an FMU's ``sources/``.

This module needs only the standard library: setup.py loads it by path,
before the package is built.
"""
from __future__ import annotations

# The generated functions the descriptor points at (bm_model's fields of the same name).
DESCRIPTOR_FUNCTIONS = ("eom", "constraints", "holonomic", "events", "lookup_arguments")


def file_name(manifest: dict) -> str:
    """The file name of the model's binding source.

    Parameters
    ----------
    manifest : dict
        The generated model's manifest (``generated/<model>_manifest.json``).

    Returns
    -------
    str
        ``<model>_fmu_binding.c``.
    """
    return f"{manifest['model']}_fmu_binding.c"


def sizes(manifest: dict) -> dict:
    """The compile-time sizes of the shared solver (BM_N, BM_M, BM_NHOL), as setup.py
    defines them for the model's extension.

    Parameters
    ----------
    manifest : dict
        The generated model's manifest (``generated/<model>_manifest.json``).

    Returns
    -------
    dict
        Macro name -> count (coordinates, constraints, holonomic constraints).
    """
    s = manifest["sizes"]
    return {"BM_N": s["n_q"], "BM_M": s["n_constraints"], "BM_NHOL": s["n_hol"]}


def binding_source(manifest: dict) -> str:
    """The C text of the model's binding: its generated functions by name and
    its ``bm_model`` descriptor.

    Parameters
    ----------
    manifest : dict
        The generated model's manifest (``generated/<model>_manifest.json``).

    Returns
    -------
    str
        The C source.
    """
    model = manifest["model"]
    upper = model.upper()
    functions = manifest["functions"]
    s = manifest["sizes"]
    lookups = s.get("n_lookups", 0)
    fields = {
        "n": f"{upper}_N_Q", "n_r": f"{upper}_N_R", "n_p": f"{upper}_N_P",
        "n_hol": f"{upper}_N_HOL", "m": f"{upper}_N_CONSTRAINTS", "n_x": f"{upper}_N_X",
        "n_events": f"{upper}_N_EVENTS", "dep_q": f"{upper}_DEPENDENT_COORDINATES",
        "dep_u": f"{upper}_DEPENDENT_SPEEDS",
    }
    for name in DESCRIPTOR_FUNCTIONS:
        fields[name] = f"{model}_{name}" if name in functions else "NULL"
    fields["n_lookups"] = f"{upper}_N_LOOKUPS" if lookups else "0"
    fields["n_tables"] = f"{upper}_N_TABLES" if lookups else "0"
    fields["lookup_table"] = f"{upper}_LOOKUP_TABLES" if lookups else "NULL"
    table = ",\n".join(f'    {{"{name}", {spec["size"]}, {model}_{name}}}'
                       for name, spec in sorted(functions.items()))
    descriptor = ",\n".join(f"        .{field} = {value}" for field, value in fields.items())
    return f"""\
/* The FMU binding of the generated model {model}, written by
 * bikemodels.fmu.binding from its manifest (source hash {manifest['source_hash']}). */
#include <stddef.h>

#include "{model}.h"
#include "fmu_plant.h"

static const fmu_function functions[] = {{
{table}
}};

const fmu_binding fmu_model_binding = {{
    .name = "{model}",
    .source_hash = "{manifest['source_hash']}",
    .model = {{
{descriptor}
    }},
    .n_functions = {len(functions)},
    .functions = functions,
}};
"""
