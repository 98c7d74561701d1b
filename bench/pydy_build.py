"""Build PyDy's Cython functions of the symbolic terms into a directory, in a
child process of bench.evaluators.PyDyEvaluator.build (so a build that
hangs in the compiler can be stopped with its process group):

    python -m bench.pydy_build DIRECTORY

Writes DIRECTORY/<function>/bench_<function>*.so and DIRECTORY/build.json
(seconds per function).
"""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from bench.evaluators import PYDY_SPLIT
from bench.symbolic import FUNCTIONS, symbolic_terms


def build(directory):
    import sympy as sm
    from pydy.codegen.cython_code import CythonMatrixGenerator
    sym = symbolic_terms(verbose=False)
    info = {}
    for name in FUNCTIONS:
        start = time.perf_counter()
        flat = sym.exprs[name]
        mats = [sm.Matrix(shape[0], shape[1], flat[a:b]) for a, b, shape in PYDY_SPLIT[name]]
        gen = CythonMatrixGenerator(sym.args(name), mats, prefix=f"bench_{name}", cse=True)
        gen.compile(tmp_dir=os.path.join(directory, name))
        info[name] = time.perf_counter() - start
        (Path(directory) / "build.json").write_text(json.dumps(info))


if __name__ == "__main__":
    build(sys.argv[1])
