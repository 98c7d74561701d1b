"""Turn every model in codegen/ into generated/: C99, CasADi, Cython shim, manifest.

Run as ``python -m codegen`` (``make generate``). The output is deterministic:
the same sources and pinned tool versions give byte-identical files.

Atomic: every file is written into a sibling directory (``.generated.new-*``
beside ``generated/``), which then replaces ``generated/`` in one step
(Linux: renameat2 RENAME_EXCHANGE; elsewhere two renames with SIGTERM, SIGINT
and SIGHUP held back in between). An exception, SIGTERM or Ctrl-C at any
point leaves either the old or the new tree, complete, and no scratch
directory or stray file; after a SIGKILL the next run removes what was left.
"""
from __future__ import annotations

import contextlib
import ctypes
import hashlib
import importlib
import json
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
from pathlib import Path

import sympy as sm

from . import derive, emit_c, emit_casadi, emit_cython
from .program import Argument, Block, build_program

CODEGEN_DIR = Path(__file__).resolve().parent
MODELS = ["whipple_toroidal", "stiff_test", "braking_ebike"]
# Function libraries: programs without mechanics (no solver descriptor).
LIBRARIES = ["tyre_library"]


def source_hash() -> str:
    """Hash of everything that shapes the output: codegen sources and tool versions."""
    digest = hashlib.sha256()
    for path in sorted(CODEGEN_DIR.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    digest.update(f"sympy=={sm.__version__}".encode())
    digest.update(f"casadi=={_casadi_version()}".encode())
    return digest.hexdigest()


def _casadi_version():
    try:
        import casadi
    except ImportError:
        return "absent"
    return casadi.__version__


def _slot_docs(quantities):
    return [f"{q.name} [{q.unit}]: {q.meaning}" for q in quantities]


def _matrix_block(name, matrix, doc, unit="", slot_names=None):
    matrix = sm.Matrix(matrix)
    return Block(name, matrix.shape, list(matrix), doc, unit, slot_names)


def build_programs(spec):
    """The straight-line programs of one model, in emission order."""
    terms = derive.constrained_terms(spec)
    syms = terms.syms
    p = [q.symbol for q in spec.parameters]
    r = [q.symbol for q in spec.inputs]
    arg_q = Argument("q", syms.q, _slot_docs(spec.coordinates))
    arg_u = Argument("u", syms.u, _slot_docs(spec.speeds))
    # Table lookups sit after the inputs in r (value, slope per lookup; spec.py).
    lookup_docs = [doc for lk in spec.lookups for doc in (
        f"{lk.name} [{lk.unit}]: table {lk.table} at the lookup argument (filled natively)",
        f"{lk.name}_slope [{lk.unit}/{lk.argument_unit}]: its slope (filled natively)")]
    arg_r = Argument("r", r + derive.lookup_symbols(spec), _slot_docs(spec.inputs) + lookup_docs)
    arg_p = Argument("p", p, _slot_docs(spec.parameters))
    # x only where a model has first-order states: a model without keeps the
    # CasADi inputs and header it always had (the C signature always has x).
    arg_x = [Argument("x", syms.x, _slot_docs(spec.states))] if spec.states else []
    n, m = len(syms.q), terms.constraint_matrix.shape[0]

    eom_blocks = [
        _matrix_block("mass_matrix", terms.mass_matrix, "M(q, x)"),
        _matrix_block("forcing", terms.forcing, "F(q, u, x, r)"),
        _matrix_block("constraint_bias", terms.constraint_bias, "(dA/dt) u"),
    ]
    if spec.states:
        eom_blocks.append(_matrix_block("state_rates", terms.state_rates,
                                        "x' = g(q, u, x, r) of the first-order states"))
    programs = [
        build_program("eom", "Terms of M(q) u' = F(q, u, r) + A(q)^T lam and A u' + (dA/dt) u = 0"
                      + (", and x' = g(q, u, x, r)." if spec.states else "."),
                      [arg_q, arg_u, *arg_x, arg_r, arg_p], eom_blocks),
        build_program("constraints", "Constraint matrix of A(q) u = 0.", [arg_q, arg_p], [
            _matrix_block("constraint_matrix", terms.constraint_matrix,
                          "A(q): holonomic gradients, then nonholonomic rows"),
        ]),
        build_program("holonomic", "Holonomic constraint residuals h(q) and their gradient.",
                      [arg_q, arg_p], [
                          _matrix_block("residual", terms.holonomic, "h(q)", "m",
                                        spec.holonomic_names),
                          _matrix_block("gradient", derive._jacobian(terms.holonomic, syms.q), "dh/dq"),
                      ]),
        build_program("energy", "Total mechanical energy (kinetic plus gravitational).",
                      [arg_q, arg_u, *arg_x, *([arg_r] if spec.lookups else []), arg_p],
                      [Block("energy", (1,), [terms.energy], "T + V", "J", ["energy"])]),
    ]
    for extra in spec.extra_outputs:
        exprs = [derive._plain(e, syms) for e in extra.expressions]
        programs.append(build_program(extra.name, extra.doc, [arg_q, arg_u, *arg_x, arg_r, arg_p],
                                      [Block(extra.name, extra.shape, exprs, extra.doc,
                                             extra.unit, extra.slot_names)]))
    if spec.events:
        exprs = [derive._plain(ev.expression, syms) for ev in spec.events]
        doc = "; ".join(f"{ev.name}: {ev.doc}" if ev.doc else ev.name for ev in spec.events)
        programs.append(build_program("events", "Event functions (zero crossings located by "
                                      "the integrators): " + doc,
                                      [arg_q, arg_u, *arg_x, arg_r, arg_p],
                                      [Block("events", (len(exprs),), exprs, doc, "",
                                             [ev.name for ev in spec.events])]))
    if spec.lookups:
        arg_r_inputs = Argument("r", r, _slot_docs(spec.inputs))
        doc = "; ".join(f"{lk.name}: {lk.doc}" if lk.doc else lk.name for lk in spec.lookups)
        programs.append(build_program("lookup_arguments", "Arguments of the table lookups "
                                      "(the native layer interpolates the tables there): "
                                      + doc, [arg_q, arg_u, *arg_x, arg_r_inputs, arg_p],
                                      [Block("lookup_arguments", (len(spec.lookups),),
                                             terms.lookup_arguments, doc, "",
                                             [lk.name for lk in spec.lookups])]))
    if spec.equilibrium is not None:
        if spec.lookups:
            raise ValueError(f"{spec.name}: exact linearisation with table lookups is not "
                             "supported")
        lin = derive.linear_terms(spec, terms)
        speed = Argument("u", [lin.speed], ["v [m/s]: reference forward speed"])
        blocks = [
            Block("q0", (n,), lin.q0, "equilibrium coordinates", "",
                  [c.name for c in spec.coordinates]),
            Block("u0", (n,), lin.u0, "equilibrium speeds", "", [c.name for c in spec.speeds]),
            _matrix_block("mass_matrix", lin.mass_matrix, "M(q0)"),
            _matrix_block("forcing", lin.forcing, "F(q0, u0, 0)"),
            _matrix_block("forcing_dq", lin.forcing_dq, "dF/dq at the equilibrium"),
            _matrix_block("forcing_du", lin.forcing_du, "dF/du at the equilibrium"),
            _matrix_block("forcing_dr", lin.forcing_dr, "dF/dr at the equilibrium"),
            _matrix_block("constraint_matrix", lin.constraint_matrix, "A(q0)"),
        ]
        for j, dA in enumerate(lin.constraint_dq):
            blocks.append(_matrix_block(f"constraint_dq{j}", dA, f"dA/dq[{j}] at q0"))
        programs.append(build_program("linear", "First-order terms at the equilibrium "
                                      "(exact; the reduction is numeric).",
                                      [speed, arg_p], blocks))
    return programs, n, m


def _manifest(spec, programs, digest, n, m):
    def table(quantities):
        return [{"name": q.name, "unit": q.unit, "meaning": q.meaning} for q in quantities]

    return {
        "model": spec.name,
        "description": spec.description,
        "references": spec.references,
        "parameters": table(spec.parameters),
        "coordinates": table(spec.coordinates),
        "speeds": table(spec.speeds),
        "inputs": table(spec.inputs),
        "states": table(spec.states),
        "events": [{"name": ev.name, "doc": ev.doc} for ev in spec.events],
        **({"lookups": [{"name": lk.name, "table": lk.table, "unit": lk.unit,
                         "argument_unit": lk.argument_unit, "doc": lk.doc}
                        for lk in spec.lookups],
            "tables": _tables(spec)} if spec.lookups else {}),
        "constraints": {"holonomic": spec.holonomic_names,
                        "nonholonomic": spec.nonholonomic_names},
        "dependent_coordinates": spec.dependent_coordinates,
        "dependent_speeds": spec.dependent_speeds,
        "sizes": {"n_q": n, "n_u": n, "n_r": len(spec.inputs), "n_p": len(spec.parameters),
                  "n_hol": len(spec.holonomic), "n_constraints": m,
                  "n_x": len(spec.states), "n_events": len(spec.events),
                  **({"n_lookups": len(spec.lookups)} if spec.lookups else {})},
        "functions": {prog.name: {"arguments": [arg.name for arg in prog.arguments],
                                  **_function_entry(prog)} for prog in programs},
        "source_hash": digest,
        "tools": {"sympy": sm.__version__, "casadi": _casadi_version()},
    }


def _tables(spec):
    """Table names in order of first use by a lookup."""
    return list(dict.fromkeys(lk.table for lk in spec.lookups))


def _function_entry(prog):
    """A program's manifest entry: output size, operation count, block layout
    (with the name of each output slot where the block names them)."""
    return {
        "size": prog.size,
        "operations": prog.operation_count(),
        "blocks": [{"name": b.name, "offset": off, "shape": list(b.shape),
                    "unit": b.unit, "doc": b.doc,
                    **({"slot_names": list(b.slot_names)} if b.slot_names else {})}
                   for b, off in prog.offsets()],
    }


def _write_outputs(name, banner, programs, manifest, constants, shim, outdir: Path):
    """The five files of one model or library: C, header, CasADi, shim, manifest."""
    manifest_json = json.dumps(manifest, indent=1, sort_keys=True) + "\n"
    files = {
        f"{name}.h": emit_c.header_source(name, banner, programs, constants, manifest_json),
        f"{name}.c": emit_c.source_file(name, banner, programs),
        f"{name}_casadi.py": emit_casadi.module_source(name, banner, programs),
        f"{name}_ext.pyx": shim(name, banner, programs),
        f"{name}_manifest.json": manifest_json,
    }
    for filename, text in files.items():
        (outdir / filename).write_text(text)


def _banner(model, digest):
    return (f"/* Generated by `make generate` (python -m codegen) from codegen/{model}.py.\n"
            f" * DO NOT EDIT: change the generator and regenerate.\n"
            f" * source hash: {digest}\n */\n")


def generate_model(name, digest, outdir: Path):
    module = importlib.import_module(f"codegen.{name}")
    spec = module.build()
    programs, n, m = build_programs(spec)
    manifest = _manifest(spec, programs, digest, n, m)
    constants = {
        "N_Q": n, "N_U": n, "N_R": len(spec.inputs), "N_P": len(spec.parameters),
        "N_HOL": len(spec.holonomic), "N_CONSTRAINTS": m,
        "N_X": len(spec.states), "N_EVENTS": len(spec.events),
        "DEPENDENT_COORDINATES": spec.dependent_coordinates,
        "DEPENDENT_SPEEDS": spec.dependent_speeds,
    }
    if spec.lookups:  # only then: other models' headers stay as they were
        tables = _tables(spec)
        constants.update(N_LOOKUPS=len(spec.lookups), N_TABLES=len(tables),
                         LOOKUP_TABLES=[tables.index(lk.table) for lk in spec.lookups])
    _write_outputs(name, _banner(name, digest), programs, manifest, constants,
                   emit_cython.shim_source, outdir)
    return manifest


def generate_library(module_name, digest, outdir: Path):
    module = importlib.import_module(f"codegen.{module_name}")
    name, programs = module.NAME, module.build_programs()
    manifest = {
        "library": name,
        "description": (module.__doc__ or "").strip().splitlines()[0],
        "functions": {
            prog.name: {
                "doc": prog.doc,
                "slots": {arg.name: len(arg.symbols) for arg in prog.arguments},
                "slot_names": {arg.name: [str(s) for s in arg.symbols] for arg in prog.arguments},
                **_function_entry(prog),
            } for prog in programs
        },
        "source_hash": digest,
        "tools": {"sympy": sm.__version__, "casadi": _casadi_version()},
    }
    banner = _banner(module_name, digest)
    _write_outputs(name, banner, programs, manifest, {}, emit_cython.library_shim_source, outdir)
    extra = getattr(module, "extra_files", None)  # a library's own further files
    for filename, text in (extra(banner, programs) if extra else {}).items():
        (outdir / filename).write_text(text)
    return manifest


def generate_all(target, models=MODELS, libraries=LIBRARIES):
    """Write every model into ``target``, all or nothing (see the module docstring)."""
    target = Path(target)
    digest = source_hash()
    start = time.perf_counter()
    target.parent.mkdir(parents=True, exist_ok=True)
    _clean_leftovers(target)
    with _signals_raise_exit():
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.new-", dir=target.parent))
        try:
            (staging / "__init__.py").write_text('"""Generated model code (see manifest files)."""\n')
            for name in models:
                t0 = time.perf_counter()
                manifest = generate_model(name, digest, staging)
                ops = {k: v["operations"] for k, v in manifest["functions"].items()}
                print(f"{name}: {time.perf_counter() - t0:.1f} s, operations after CSE: {ops}")
            for name in libraries:
                t0 = time.perf_counter()
                manifest = generate_library(name, digest, staging)
                ops = {k: v["operations"] for k, v in manifest["functions"].items()}
                print(f"{name}: {time.perf_counter() - t0:.1f} s, operations after CSE: {ops}")
            _make_like_a_directory_of_ours(staging)
            _swap_in(staging, target)
        finally:
            with _signals_held():  # a second SIGTERM must not cut the clean-up short
                shutil.rmtree(staging, ignore_errors=True)  # the new tree's scratch, or the old tree
                _clean_leftovers(target)
    print(f"{target}/ written in {time.perf_counter() - start:.1f} s")


_HELD_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGINT", "SIGHUP") if hasattr(signal, n))
# Python runs signal handlers in the main thread; while "holding", a signal
# is only noted, and acted on when the swap is done. (Masking with
# pthread_sigmask would not do: the kernel may hand a process-wide SIGTERM
# to another thread, e.g. one of a BLAS pool, and Python then acts on it.)
_HOLD = {"depth": 0, "pending": None}


def _stop(signum):
    if signum == getattr(signal, "SIGINT", None):
        raise KeyboardInterrupt
    raise SystemExit(128 + signum)


@contextlib.contextmanager
def _signals_raise_exit():
    """SIGTERM, SIGHUP (and Ctrl-C) raise SystemExit (KeyboardInterrupt), so
    that the clean-up in ``finally`` runs; held back inside _signals_held().
    Only in the main thread (elsewhere signal handlers cannot be set)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        if _HOLD["depth"]:
            _HOLD["pending"] = signum
        else:
            _stop(signum)

    previous = {sig: signal.signal(sig, handler) for sig in _HELD_SIGNALS}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


@contextlib.contextmanager
def _signals_held():
    """Act on SIGTERM, SIGINT and SIGHUP only when leaving: the swap and the
    clean-up are not cut short."""
    _HOLD["depth"] += 1
    try:
        yield
    finally:
        _HOLD["depth"] -= 1
        pending = _HOLD["pending"]
        if pending is not None and not _HOLD["depth"]:
            _HOLD["pending"] = None
            _stop(pending)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two directories in one system call (Linux renameat2
    RENAME_EXCHANGE); False where that is not available."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_uint]
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    return False  # e.g. a file system without RENAME_EXCHANGE: use the fallback


def _swap_in(staging: Path, target: Path):
    """Put the tree at ``staging`` at ``target``. The previous tree ends up
    at ``staging`` (exchange) or at ``.<target>.old-<pid>``, both removed by
    the caller's clean-up."""
    with _signals_held():
        if not target.exists():
            os.rename(staging, target)
            return
        if _exchange(staging, target):
            return
        old = target.with_name(f".{target.name}.old-{os.getpid()}")
        os.rename(target, old)
        try:
            os.rename(staging, target)
        except BaseException:
            os.rename(old, target)
            raise


def _clean_leftovers(target: Path):
    """Remove what a killed run (SIGKILL, power loss) left beside ``target``;
    put the old tree back if a fallback swap was cut between its renames."""
    leftovers = sorted(target.parent.glob(f".{target.name}.old-*"))
    if leftovers and not target.exists():
        os.rename(leftovers.pop(), target)
    for path in leftovers + sorted(target.parent.glob(f".{target.name}.new-*")):
        shutil.rmtree(path, ignore_errors=True)


def _make_like_a_directory_of_ours(path: Path):
    """mkdtemp makes 0700; give the tree the permissions mkdir would."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o777 & ~umask)


def main(target="generated"):
    if os.environ.get("PYTHONHASHSEED") != "0":
        # sympy's internal orderings can follow string hashes: pin them.
        os.environ["PYTHONHASHSEED"] = "0"
        os.execv(sys.executable, [sys.executable, "-m", "codegen", target])
    generate_all(target)
