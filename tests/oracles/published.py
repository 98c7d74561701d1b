"""Published reference numbers, read from tests/data/published/whipple.md.

The file quotes Meijaard et al. (2007) section 5 and Table 2 (and their
transcriptions in DynamicistToolKit and sympy's test_kane3.py). Reading it
rather than retyping keeps one copy of the numbers; a missing file fails.
"""
from __future__ import annotations

import ast
import math
import re
from functools import lru_cache

import numpy as np
from tests.paths import PUBLISHED

WHIPPLE_MD = PUBLISHED / "whipple.md"


@lru_cache(maxsize=None)
def _text():
    return WHIPPLE_MD.read_text()


def matrix(name):
    """M, C1, K0 or K2 of section 5."""
    match = re.search(rf"^- {name} = (\[\[.*\]\])\s*$", _text(), re.M)
    return np.array(ast.literal_eval(match.group(1)))


def characteristic(name):
    match = re.search(rf"^- {name}: ([-0-9.eE]+)\s*$", _text(), re.M)
    return float(match.group(1))


def table2_eigenvalues():
    """{speed: sorted complex eigenvalues} of Table 2."""
    out = {}
    for match in re.finditer(r"^- v = (\d+): (.*)$", _text(), re.M):
        pairs = ast.literal_eval("[" + match.group(2) + "]")
        out[float(match.group(1))] = np.array([complex(a, b) for a, b in pairs])
    return out


def table1():
    """{name: value [SI]} of Meijaard's Table 1, the benchmark's 26 parameters
    (``pi/10`` for lam as the paper gives it)."""
    section = _text().split("## Table 1", 1)[1].split("\n## ", 1)[0]
    rows = [[cell.strip() for cell in line.strip().strip("|").split("|")]
            for line in section.splitlines() if line.startswith("|") and "---" not in line]
    values = {}
    for names, numbers in zip(rows[0::2], rows[1::2]):
        for name, text in zip(names, numbers):
            values[name] = math.pi / 10 if text == "pi/10" else float(text)
    return values
