"""The benchmarks: each ``bench_*.py`` measures the installed, compiled
bikemodels against baselines, side by side in one process.

Run them from the checkout root (where ``codegen/``, needed by the symbolic
baselines, imports from; the src layout keeps the uncompiled package off
that path)::

    .venv/bin/python -m bench.run_all            # every script (what `make bench` runs)
    .venv/bin/python -m bench.bench_rhs          # one of them

Shared modules: ``paths`` (the checkout), ``installed`` (the check that the
compiled package is there), ``machine`` (the machine and versions printed
above each table), ``whipple_case`` (the benchmark bicycle and its states),
``symbolic`` (the sympy terms the generated C was emitted from),
``evaluators`` (those terms evaluated by lambdify, PyDy, symengine, CasADi
and our C), ``reduction`` (the native solver's reduction, in numpy),
``timing`` and ``tables``.
"""
