"""`make bench` writes the benchmarks page's current results (bench/report.py),
and the documentation includes that page when it is there (docs/conf.py).
Made-up runs: the real ones take many minutes."""
import importlib.util
import re

import pytest

from bench.report import ScriptRun, markdown, write_page
from tests.paths import ROOT

RUNS = [ScriptRun("bench_rhs.py", "ok", 12.34,
                  "1a. RHS, one call\njob   ours  lambdify\n----\nrhs  2.6 us  101x\n"),
        ScriptRun("bench_tyre.py", "FAILED (exit 1)", 0.5, "a line with ``` inside\n")]
MACHINE = "machine: nproc = 2, CPU = made-up\nversions: python 3.11"


def test_the_page_has_a_summary_row_per_script_and_each_output_verbatim():
    page = markdown(RUNS, MACHINE, "2026-12-21 15:00 UTC")
    assert page.startswith("Measured by `make bench` on 2026-12-21 15:00 UTC, on this machine:\n\n"
                           "```text\nmachine: nproc = 2, CPU = made-up\nversions: python 3.11\n```\n")
    assert "| [`bench_rhs.py`](#bench_rhspy) | 12.3 | ok |" in page
    assert "| [`bench_tyre.py`](#bench_tyrepy) | 0.5 | FAILED (exit 1) |" in page
    # each output in a code block, as printed (its aligned columns intact)
    assert "### bench_rhs.py\n\n```text\n1a. RHS, one call\njob   ours  lambdify\n----\n" in page
    # an output holding a fence gets a longer one, so it cannot close the block early
    assert "\n````text\na line with ``` inside\n````\n" in page


def test_the_page_is_written_whole_into_its_folder(tmp_path):
    path = write_page(RUNS, MACHINE, "now", tmp_path / "_generated" / "benchmarks.md")
    assert path.read_text() == markdown(RUNS, MACHINE, "now")
    assert [p.name for p in path.parent.iterdir()] == ["benchmarks.md"]  # no temporary left


@pytest.fixture
def conf(monkeypatch, tmp_path):
    spec = importlib.util.spec_from_file_location("docs_conf", ROOT / "docs" / "conf.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.setattr(module, "BENCH_RESULTS", tmp_path / "benchmarks.md")
    return module


def _benchmarks_page(conf):
    source = [(ROOT / "docs" / "benchmarks.md").read_text()]
    conf._benchmark_results(None, "benchmarks", source)
    return source[0]


def test_the_docs_include_the_written_page(conf):
    write_page(RUNS, MACHINE, "2026-12-21 15:00 UTC", conf.BENCH_RESULTS)
    page = _benchmarks_page(conf)
    assert conf.BENCH_MARKER not in page
    current = page.split("## Current results", 1)[1]
    assert re.match(r"\s*Measured by `make bench` on 2026-12-21 15:00 UTC", current)


def test_without_a_run_the_docs_say_how_to_get_one(conf):
    page = _benchmarks_page(conf)
    assert conf.BENCH_MARKER not in page and "`make bench` writes them" in page
