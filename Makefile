# spraybench: `make report` and `make test` are the interface (see README.md).
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

# Compiled CasADi code lives in an ignored, project-local cache.
export SPRAYBENCH_CACHE_DIR ?= $(CURDIR)/.cache/spraybench
export MPLBACKEND := Agg
# One BLAS thread: the workloads are small matrices, and threaded BLAS on a shared 2-core
# machine made SciPy's expm 5x slower in measurements.
export OPENBLAS_NUM_THREADS := 1
export OMP_NUM_THREADS := 1

.PHONY: install report report-quick test lint bench clean help

help:
	@echo "make report   create .venv, install, regenerate reports/ (the main job; not the benchmarks)"
	@echo "make test     create .venv if missing, install, lint, run pytest"
	@echo "make lint     ruff + mypy"
	@echo "make bench    benchmarks -> reports/performance.md (many minutes: the C++ harness, the film at scale, IK round trips)"
	@echo "make clean    remove caches (keeps .venv)"

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install -q -e ".[test]"
	@touch $(STAMP)

install: $(STAMP)

# The studies only: the benchmarks (performance.*, machine-dependent, many minutes with the C++
# harness, the film at scale and the IK round trips) are `make bench`; the report keeps them.
report: install
	$(BIN)/spraybench report --no-bench

report-quick: install
	$(BIN)/spraybench report --quick --out $(or $(OUT),/tmp/spraybench-quick)

# mypy resolves the installed names (spraybench.models, ...) through a tree of links in the
# cache: it does not follow setuptools' editable-install import hook.
TYPECHECK := .cache/typecheck

lint: install
	$(BIN)/ruff check models ocp studies tests
	@mkdir -p $(TYPECHECK)/spraybench
	@for d in models ocp studies; do ln -sfn ../../../$$d $(TYPECHECK)/spraybench/$$d; done
	MYPYPATH=$(TYPECHECK) $(BIN)/mypy -p spraybench.models -p spraybench.ocp -p spraybench.studies

test: install lint
	$(BIN)/python -m pytest -q

bench: install
	$(BIN)/spraybench bench

clean:
	rm -rf .cache .pytest_cache .mypy_cache .ruff_cache
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
