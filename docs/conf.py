"""Sphinx configuration of the bikemodels documentation (``make docs``).

Built from the checkout: the compiled package is imported (the API reference
reads its docstrings, the CLI reference its argparse parser), so the package
must be installed or on PYTHONPATH.
"""
import sys
from pathlib import Path

import bikemodels

DOCS = Path(__file__).parent
sys.path.insert(0, str(DOCS))  # gallery_figures, the gallery's scraper of figure files
# `make bench` writes the current figures here; the benchmarks page includes
# them when present (a generated file, never committed).
BENCH_RESULTS = DOCS / "_generated" / "benchmarks.md"
BENCH_MARKER = "<!-- bench-results -->"

project = "bikemodels"
author = "the bikemodels authors"
copyright = "the bikemodels authors, BSD 3-Clause"
release = bikemodels.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinxarg.ext",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "_generated", "Thumbs.db", ".DS_Store"]

# The gallery: every examples/*.py runs in each build (a few seconds each),
# its output and figures under it, into gallery/ (generated, not committed).
# abs_controller.py is the C controller's ctypes side, a module the tests,
# the bench and the examples load, not an example.
sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "gallery",
    "filename_pattern": r"\.py$",
    "ignore_pattern": r"^abs_controller\.py$",
    "image_scrapers": ("matplotlib", "gallery_figures.written_figures"),
    "abort_on_example_error": True,
    "write_computation_times": False,
    "download_all_examples": False,
}
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True  # dataclass fields are documented once, in "Attributes"

html_theme = "furo"
html_title = f"bikemodels {release}"


def _benchmark_results(app, docname, source):
    """Put the file `make bench` wrote into the benchmarks page, or say how to get it."""
    if docname != "benchmarks":
        return
    if BENCH_RESULTS.is_file():
        text = BENCH_RESULTS.read_text()
    else:
        text = ("No current results in this build: `make bench` writes them to "
                "`docs/_generated/benchmarks.md`, which this page then includes.")
    source[0] = source[0].replace(BENCH_MARKER, text)


def _reread_benchmarks(app, env, added, changed, removed):
    """The benchmarks page is read again in every build: `make bench` may have written its results since."""
    return ["benchmarks"]


def _plain_bars(app, what, name, obj, options, lines):
    """Docstrings write |x| for an absolute value; reST would read a substitution."""
    for i, line in enumerate(lines):
        row = line.strip()
        if not (row.startswith("+-") or (row.startswith("|") and row.endswith("|") and len(row) > 2)):
            lines[i] = line.replace("|", "\\|")  # not a reST table row


def setup(app):
    app.connect("source-read", _benchmark_results)
    app.connect("env-get-outdated", _reread_benchmarks)
    app.connect("autodoc-process-docstring", _plain_bars)
