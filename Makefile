# msrm_sym: every target sets up the local virtual environment on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: all venv demo test lint codegen firmware-check bench bench-quick clean

all: test

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(PY) -m msrm_sym.summary

test: $(STAMP)
	$(PY) -m pytest -q

codegen: $(STAMP)
	$(PY) -m msrm_sym.codegen

lint: $(STAMP)
	$(VENV)/bin/ruff check .

clean:
	rm -rf build out .pytest_cache
