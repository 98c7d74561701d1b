"""The benchmark page's current results: what `make bench` printed, as Markdown.

``python -m bench.run_all`` writes docs/_generated/benchmarks.md (git-ignored);
the documentation's benchmarks page includes it (docs/conf.py). The page is
the scripts' own tables, verbatim, one section each, under a summary of the
run: when, on what machine, how long each script took and whether it
succeeded.
"""
from __future__ import annotations

import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

from bench.paths import ROOT

PAGE = ROOT / "docs" / "_generated" / "benchmarks.md"


@dataclass
class ScriptRun:
    """One bench script's run: its file name, "ok" or why not, wall seconds, what it printed."""
    name: str
    result: str
    seconds: float
    output: str


def _fence(text):
    """A code fence longer than any backtick run inside ``text``."""
    longest = max((len(run) for run in re.findall(r"`+", text)), default=0)
    return "`" * max(3, longest + 1)


def markdown(runs, machine, when):
    """The page: a summary table of ``runs``, then each script's output."""
    lines = [f"Measured by `make bench` on {when}" + (", on this machine:" if machine else ".")]
    if machine:
        lines += ["", _fence(machine) + "text", machine, _fence(machine)]
    lines += ["", "| script | wall time [s] | result |", "|---|---:|---|"]
    lines += [f"| [`{r.name}`](#{_anchor(r.name)}) | {r.seconds:.1f} | {r.result} |" for r in runs]
    for r in runs:
        fence = _fence(r.output)
        lines += ["", f"### {r.name}", "", fence + "text", r.output.rstrip("\n"), fence]
    return "\n".join(lines) + "\n"


def _anchor(name):
    """The id myst gives the heading ``name`` (myst_heading_anchors in docs/conf.py)."""
    return re.sub(r"[^\w\- ]", "", name.lower()).replace(" ", "-")


def write_page(runs, machine, when, path=PAGE):
    """Write the page whole (a temporary file renamed into place); returns ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as stream:
            stream.write(markdown(runs, machine, when))
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    return path
