# msrm_sym: every target sets up the local virtual environment on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: all venv bytecode demo test test-quick lint codegen wheel docs firmware-check bench bench-quick clean

all: test

$(STAMP): pyproject.toml setup.py
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet --no-compile -e ".[dev]"
	$(PY) -m compileall -qq -j 0 -x '/tests?/' $(VENV)/lib
	touch $(STAMP)

venv: $(STAMP)

# The package's and the tests' bytecode, written once on all cores: the suite starts many
# Python processes, and where PYTHONDONTWRITEBYTECODE is set each would compile every module
# it imports again. (pip installs the dependencies with --no-compile and the venv is compiled
# the same way above: one compiler per core instead of pip's one, and without the
# dependencies' own test suites, a third of their files, which nothing here imports.)
bytecode: $(STAMP)
	$(PY) -m compileall -qq -j 0 msrm_sym tests benchmarks

# The paper's results section: Tables 4-5, Figs. 5-13 and report.md in out/.
demo: $(STAMP)
	$(PY) -m msrm_sym summary
	$(PY) -m msrm_sym reproduce --out out

# The whole suite on two workers (pytest-xdist; a module whose fixture is heavy, such as the
# wheel, Dask, QEMU or the browser, is an xdist_group run on one worker; the heaviest first,
# tests/conftest.py, in its order: --no-loadscope-reorder): tests/, the docstring examples
# (--doctest-modules, pyproject.toml), the layers contract (tests/test_house.py runs
# lint-imports) and the wheel test (build, install into a fresh venv, run without a compiler).
test: $(STAMP) bytecode
	$(PY) -m pytest -q -n 2 --dist loadgroup --no-loadscope-reorder

# The same without the wheel test (never skipped when CI=true).
test-quick: $(STAMP) bytecode
	MSRM_SKIP_WHEEL=1 $(PY) -m pytest -q -n 2 --dist loadgroup --no-loadscope-reorder

# dist/msrm_sym-<version>-py3-none-<platform>.whl (generated C, examples and stripped prebuilt
# libraries inside), then checked as an index would: the platform tag is the manylinux one
# the libraries allow (setup.py; `auditwheel show` on Linux agrees), `twine check` (metadata)
# and `check-wheel-contents` (no duplicate files; its settings in pyproject.toml).
wheel: $(STAMP)
	rm -f dist/msrm_sym-*.whl
	$(PY) -m pip wheel --no-deps -w dist .
	if [ "$$(uname -s)" = Linux ]; then $(PY) -m auditwheel show dist/msrm_sym-*.whl; fi
	$(PY) -m twine check --strict dist/msrm_sym-*.whl
	$(VENV)/bin/check-wheel-contents dist/msrm_sym-*.whl

# The API reference (docs/conf.py; the docs extra, in dev): build/docs/html/index.html.
# Warnings are errors; nothing is fetched (no intersphinx), no example is run.
docs: $(STAMP)
	$(PY) -m sphinx -W --keep-going -j auto -b html docs build/docs/html

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/lint-imports

codegen: $(STAMP)
	$(PY) -m msrm_sym.codegen

# Both charts (the paper's and the curvature vector's float C). Also records the stack
# figures and regenerates, so the float headers quote them.
firmware-check: $(STAMP)
	$(PY) -m msrm_sym.firmware.check generated/float --json build/firmware-check.json \
		--record-stack msrm_sym/codegen/stack_usage.json
	$(PY) -m msrm_sym.firmware.check generated/curvature_vector/float \
		--json build/firmware-check-curvature-vector.json \
		--record-stack msrm_sym/codegen/stack_usage.json
	$(PY) -m msrm_sym.codegen

bench: $(STAMP)
	$(PY) -m pip install --quiet -e ".[dev,bench]"
	$(PY) benchmarks/bench.py

bench-quick: $(STAMP)
	$(PY) -m pip install --quiet -e ".[dev,bench]"
	$(PY) benchmarks/bench.py --quick

clean:
	rm -rf build dist out .pytest_cache
