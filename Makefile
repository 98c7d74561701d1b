# Quick start: `make demo` (set up, run the stability analysis of the benchmark
# with a crowned rear tyre) and `make test` (set up, run the tests).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# Everything the installed package is built from: reinstall when any changes.
SOURCES := pyproject.toml setup.py $(shell find src generated -type f \
	\( -name '*.py' -o -name '*.pyx' -o -name '*.pxi' -o -name '*.c' -o -name '*.h' \
	-o -name '*.json' -o -name '*.tir' -o -name '*.toml' -o -name '*.yaml' -o -name '*.yml' -o -name '*.txt' -o -name '*.csv' \) -not -path '*/__pycache__/*' 2>/dev/null)

.PHONY: setup install test test-slow demo generate bench docs docs-check clean sundials tbb chromium

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip

setup: $(BIN)/python

# SUNDIALS (CVODE: the stiff integrator, linked by the native models). Debian
# and Ubuntu: libsundials-dev via apt-get (root, or sudo); elsewhere install
# SUNDIALS >= 6 and set SUNDIALS_DIR (see setup.py).
SUNDIALS_HEADER ?= $(if $(SUNDIALS_DIR),$(SUNDIALS_DIR)/include/cvode/cvode.h,/usr/include/cvode/cvode.h)
sundials:
	@test -f $(SUNDIALS_HEADER) || { \
		SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
		$$SUDO apt-get update -q && $$SUDO apt-get install -y -q libsundials-dev; }

# oneTBB 2021 (libtbb.so.12): ecospy, the FMI 3 importer the tests check the
# FMUs with besides FMPy, links it and its wheel does not carry it. Debian and
# Ubuntu: libtbb12 via apt-get; elsewhere install oneTBB 2021.
tbb:
	@/sbin/ldconfig -p | grep -q 'libtbb\.so\.12 ' || { \
		SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
		$$SUDO apt-get update -q && $$SUDO apt-get install -y -q libtbb12; }

install: $(VENV)/.installed
$(VENV)/.installed: $(BIN)/python $(SOURCES) | sundials tbb
	$(BIN)/python -m pip install ".[test]"
	touch $@

# Tests run against the installed package (the src layout keeps the
# uncompiled tree off sys.path); the slowest 15 are listed. The slow ones
# (symbolic re-derivations, FMU rebuilds, Dask worker kills, long maps) are marked slow: `make test-slow` (CI runs it once).
# tests/docs open the built site in a browser: `make docs-check` runs them.
test: install
	$(BIN)/pytest tests -q -m "not slow" --ignore=tests/docs --durations=15

test-slow: install
	$(BIN)/pytest tests -q -m slow --durations=5

demo: install
	mkdir -p out
	$(BIN)/bikemodels stability --rear-crown 0.3 --speeds 0:10:0.5 --plot out/eigenvalues_rear_crown_0.3.png \
		| tee out/stability_rear_crown_0.3.txt
	@echo "table: out/stability_rear_crown_0.3.txt   plot: out/eigenvalues_rear_crown_0.3.png"

# Symbolic derivation -> generated/ (needs only the pinned sympy and casadi).
generate: $(BIN)/python
	$(BIN)/python -m pip install -q "sympy==1.14.0" "casadi==3.8.2"
	$(BIN)/python -m codegen generated

bench: install
	$(BIN)/python -m pip install -q ".[bench]"
	$(BIN)/python -m bench.run_all

# The documentation site, warnings as errors: the API reference imports the
# installed package (docstrings), the CLI reference its argparse parser.
# The docs extra's pins alone: `pip install ".[docs]"` would rebuild the package.
$(VENV)/.docs-installed: $(VENV)/.installed pyproject.toml
	$(BIN)/python -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']['docs']))" > $(VENV)/docs-requirements.txt
	$(BIN)/python -m pip install -q -r $(VENV)/docs-requirements.txt
	touch $@

docs: $(VENV)/.docs-installed
	$(BIN)/python -m sphinx -b html -W --keep-going docs docs/_build/html
	@echo "site: docs/_build/html/index.html"

# Headless Chromium for tests/docs: Debian's chromium and chromium-driver via
# apt-get (root, or sudo); elsewhere put chromium and chromedriver on PATH.
chromium:
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || { \
		SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
		$$SUDO apt-get update -q && $$SUDO apt-get install -y -q chromium chromium-driver; }

# Every internal link and image of the built site resolves, read from the
# HTML and then as headless Chromium loads each page (tests/docs; the index's
# screenshot: docs/_build/screenshot-index.png). Not part of `make test`.
docs-check: docs | chromium
	$(BIN)/python docs/check_site.py docs/_build/html
	$(BIN)/pytest tests/docs -q

clean:
	rm -rf build out $(VENV) *.egg-info docs/_build docs/gallery
