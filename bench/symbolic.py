"""The sympy terms the generated Whipple C was emitted from, for the baselines.

``codegen.derive.constrained_terms`` of ``codegen.whipple_toroidal``,
flattened exactly as ``codegen.generate.build_programs`` does: eom = [M, F,
(dA/dt) u], constraints = A, holonomic = [h, dh/dq], so each flat list has
its C function's layout. ``codegen`` is the checkout's (it is not
installed): the scripts run from the checkout root, which puts it on the
import path.
"""
from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from bench.paths import ROOT

FUNCTIONS = ("eom", "constraints", "holonomic")
FUNCTION_ARGS = {"eom": ("q", "u", "r", "p"), "constraints": ("q", "p"), "holonomic": ("q", "p")}


@dataclass
class Symbolic:
    q: list
    u: list
    r: list
    p: list
    exprs: dict  # name -> flat list of sympy expressions (C layout)
    cse: dict  # name -> (temporaries, outputs) from sympy.cse(order="canonical")
    source_hash: str
    seconds: float  # time to derive (or load)
    cached: bool

    def args(self, name):
        return [getattr(self, a) for a in FUNCTION_ARGS[name]]


# The codegen sources the Whipple terms come from (other models' files do not count).
CODEGEN_SOURCES = ("derive.py", "program.py", "spec.py", "whipple_toroidal.py")


def _codegen_hash():
    digest = hashlib.sha256()
    for name in CODEGEN_SOURCES:
        path = ROOT / "codegen" / name
        digest.update(name.encode())
        digest.update(path.read_bytes() if path.exists() else b"")
    import sympy
    digest.update(sympy.__version__.encode())
    return digest.hexdigest()


def symbolic_terms(verbose=True) -> Symbolic:
    """M, F, (dA/dt)u, A, h, dh/dq of the model, in plain symbols, with their CSE.

    The flat lists are built exactly as codegen.generate.build_programs
    builds the C programs; the CSE is the one codegen.program.build_program
    applies (sympy.cse, order="canonical"). Cached in the temp directory
    (deriving takes ~10 s), keyed by a hash of the codegen sources used and
    the sympy version.
    """
    import sympy as sm
    digest = _codegen_hash()
    cache = Path(tempfile.gettempdir()) / f"bikemodels-bench-symbolic-{digest[:20]}.pickle"
    start = time.perf_counter()
    if cache.exists():
        try:
            with cache.open("rb") as fh:
                data = pickle.load(fh)
            sym = Symbolic(**data, source_hash=digest, seconds=time.perf_counter() - start,
                           cached=True)
            if verbose:
                print(f"symbolic terms: loaded from {cache} in {sym.seconds:.1f} s")
            return sym
        except Exception as exc:  # a stale or broken cache: rebuild
            print(f"symbolic cache unusable ({exc}); rebuilding")
    from codegen import derive, whipple_toroidal
    spec = whipple_toroidal.build()
    terms = derive.constrained_terms(spec)
    q, u = terms.syms.q, terms.syms.u
    exprs = {
        "eom": list(terms.mass_matrix) + list(terms.forcing) + list(terms.constraint_bias),
        "constraints": list(terms.constraint_matrix),
        "holonomic": list(terms.holonomic) + list(terms.holonomic.jacobian(q)),
    }
    cse = {}
    for name, flat in exprs.items():
        temps, outs = sm.cse([sm.sympify(e) for e in flat],
                             symbols=sm.numbered_symbols("t", real=True), order="canonical")
        cse[name] = (temps, outs)
    data = dict(q=q, u=u, r=[x.symbol for x in spec.inputs], p=[x.symbol for x in spec.parameters],
                exprs=exprs, cse=cse)
    try:
        tmp = cache.with_suffix(f".{os.getpid()}.tmp")
        with tmp.open("wb") as fh:
            pickle.dump(data, fh)
        os.replace(tmp, cache)
    except OSError:
        pass
    sym = Symbolic(**data, source_hash=digest, seconds=time.perf_counter() - start, cached=False)
    if verbose:
        print(f"symbolic terms: derived (codegen build + constrained_terms + cse) "
              f"in {sym.seconds:.1f} s; cached at {cache}")
    return sym


def check_manifest_order(sym: Symbolic, manifest):
    """The symbol orders must be the compiled model's array orders."""
    names = {
        "q": [x["name"] for x in manifest["coordinates"]],
        "r": [x["name"] for x in manifest["inputs"]],
        "p": [x["name"] for x in manifest["parameters"]],
    }
    assert [s.name for s in sym.q] == [f"q_{n}" for n in names["q"]], "coordinate order differs"
    assert [s.name for s in sym.u] == [f"u_{n}" for n in names["q"]], "speed order differs"
    assert [s.name for s in sym.r] == names["r"], "input order differs"
    assert [s.name for s in sym.p] == names["p"], "parameter order differs"
