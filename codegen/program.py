"""A straight-line program: named inputs, CSE'd temporaries, flat outputs.

Both emitters (C99 and CasADi) print the same program, so the two back ends
evaluate literally the same sequence of operations.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sm


@dataclass
class Argument:
    """One input array of an emitted function, e.g. ``q`` with named slots."""

    name: str
    symbols: list
    slot_doc: list  # one "name [unit]: meaning" string per slot


@dataclass
class Block:
    """One named output block inside a function's flat output array."""

    name: str
    shape: tuple
    expressions: list
    doc: str
    unit: str = ""
    slot_names: list | None = None  # one name per expression, where the slots have names

    def __post_init__(self):
        if self.slot_names is not None and len(self.slot_names) != len(self.expressions):
            raise ValueError(f"block {self.name}: {len(self.slot_names)} slot names for "
                             f"{len(self.expressions)} expressions")


@dataclass
class Program:
    name: str
    doc: str
    arguments: list  # of Argument
    blocks: list  # of Block
    temporaries: list  # of (symbol, expression)
    outputs: list  # flat list of expressions over temporaries and arguments

    @property
    def size(self) -> int:
        return len(self.outputs)

    def offsets(self):
        offset = 0
        for block in self.blocks:
            yield block, offset
            offset += len(block.expressions)

    def operation_count(self) -> int:
        ops = sum(sm.count_ops(expr) for _, expr in self.temporaries)
        return ops + sum(sm.count_ops(expr) for expr in self.outputs)


def build_program(name, doc, arguments, blocks) -> Program:
    """Common-subexpression elimination over all blocks of one function."""
    flat = [sm.sympify(e) for block in blocks for e in block.expressions]
    allowed = {s for arg in arguments for s in arg.symbols}
    free = set().union(*(e.free_symbols for e in flat)) if flat else set()
    unknown = free - allowed
    if unknown:
        raise ValueError(f"{name}: expressions use symbols that are no argument slot: "
                         f"{sorted(map(str, unknown))}")
    temp_symbols = sm.numbered_symbols("t", real=True)
    temporaries, outputs = sm.cse(flat, symbols=temp_symbols, order="canonical")
    return Program(name, doc, arguments, blocks, temporaries, outputs)
