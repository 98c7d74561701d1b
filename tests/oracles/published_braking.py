"""Published numbers for the braking model, read from tests/data/published/braking.md."""
from __future__ import annotations

import re
from functools import lru_cache
from tests.paths import PUBLISHED

BRAKING_MD = PUBLISHED / "braking.md"


@lru_cache(maxsize=None)
def _text():
    return BRAKING_MD.read_text()


def number(key):
    match = re.search(rf"^- {key}: ([-0-9.eE]+)\s*$", _text(), re.M)
    if match is None:
        raise KeyError(f"{key} not in {BRAKING_MD}")
    return float(match.group(1))
