# The dependency graph of the project. `make test` and `make book` are the two entry points;
# each creates .venv from environment.txt first (again whenever environment.txt changes).
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PY := $(BIN)/python
export MPLBACKEND := Agg
export PYDEVD_DISABLE_FILE_VALIDATION := 1

SRC := $(shell find src -name '*.py' 2>/dev/null)
PANEL_NB := notebooks/panel.ipynb
GEN := book/_generated
FS := 1.0 0.75 0.5
ALPHAS := 0 15 35
PANELS := $(foreach f,$(FS),$(foreach a,$(ALPHAS),$(GEN)/panels/f$(f)_a$(a)/panel.ipynb))
DEM ?= true

.PHONY: all setup test check book figures bench clean distclean

all: book

setup: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -r environment.txt
	$(BIN)/pip install --quiet --no-deps --no-build-isolation -e .
	$(BIN)/python -m ipykernel install --prefix $(VENV) --name python3 >/dev/null
	touch $@

test: $(STAMP)
	$(BIN)/pytest -q

# The slow tests, the full book and the offline-rendering browser check.
check: $(STAMP) book
	$(BIN)/pytest -q -m "slow or not slow"

clean:
	rm -rf book/_build $(GEN) bench/out

distclean: clean
	rm -rf $(VENV)

bench: $(STAMP)
	$(PY) -m incipient.benchmarks --out $(GEN)/bench/benchmarks.json
