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

# The paper's results section: Tables 4-5, Figs. 5-13 and report.md in out/.
demo: $(STAMP)
	$(PY) -m msrm_sym.cli summary
	$(PY) -m msrm_sym.cli reproduce --out out

test: $(STAMP)
	$(PY) -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check .

codegen: $(STAMP)
	$(PY) -m msrm_sym.codegen

# Also records the stack figures and regenerates, so the float headers quote them.
firmware-check: $(STAMP)
	$(PY) -m msrm_sym.firmware.check generated/float --json build/firmware-check.json \
		--record-stack msrm_sym/codegen/stack_usage.json
	$(PY) -m msrm_sym.codegen

bench: $(STAMP)
	$(PY) -m pip install --quiet -e ".[dev,bench]"
	$(PY) benchmarks/bench.py

bench-quick: $(STAMP)
	$(PY) -m pip install --quiet -e ".[dev,bench]"
	$(PY) benchmarks/bench.py --quick

clean:
	rm -rf build out .pytest_cache
