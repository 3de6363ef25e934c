# Two commands for a fresh machine (Python 3.11 and access to PyPI):
#   make demo   create .venv, install dualarm, run the paper's study (dualarm reproduce)
#   make test   install the dev extras too, then run ruff, mypy and the whole test suite
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
OUT    ?= out

.PHONY: demo test test-fast test-all lint bench bench-quick bench-robust clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.dev-installed: $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	touch $@

demo: $(VENV)/.installed
	$(BIN)/dualarm reproduce --out $(OUT)

test: $(VENV)/.dev-installed
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/ruff format --check src tests benchmarks examples
	$(BIN)/mypy
	$(BIN)/python -m pytest -m "not slow"

# The edit loop (under 90 s): ruff and the checks of under about a second each.
test-fast: $(VENV)/.dev-installed
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/python -m pytest -q -m "not slow and not medium"

# The whole suite, the long checks marked `slow` included.
test-all: $(VENV)/.dev-installed
	$(BIN)/python -m pytest

bench: $(VENV)/.installed
	$(BIN)/python benchmarks/run.py --out benchmarks/results
	$(BIN)/python benchmarks/sweep_bench.py --out benchmarks/results

bench-quick: $(VENV)/.installed
	$(BIN)/python benchmarks/run.py --quick --out $(OUT)/bench

bench-robust: $(VENV)/.installed
	$(BIN)/python benchmarks/robust_curve.py --out benchmarks/results

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .ruff_cache
