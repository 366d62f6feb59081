# microbot_rl — `make help` lists the targets.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
# Numba and torch each spawn a thread pool; on 2 cores one thread per pool is the fast setting.
export NUMBA_NUM_THREADS ?= 2
export OMP_NUM_THREADS ?= 1

.DEFAULT_GOAL := help
# glibc keeps freed buffers mapped instead of returning them to the OS on every torch op.
TRAIN_ENV := GLIBC_TUNABLES=glibc.malloc.mmap_threshold=4294967296:glibc.malloc.trim_threshold=4294967296 NUMBA_NUM_THREADS=1

.PHONY: help install test test-slow lint bench clean train-freespace train-vessel eval-lowlevel

help: ## list the targets
	@grep -hE '^[a-zA-Z0-9_-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  %-18s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	touch $(STAMP)

install: $(STAMP) ## create .venv and install the package with its pinned dependencies

lint: $(STAMP) ## ruff lint (fails on any error)
	$(PY) -m ruff check microbot_rl tests
	$(PY) -m ruff format --check microbot_rl tests

test: lint ## lint, then the default test suite (sets up .venv on a fresh machine)
	$(PY) -m pytest -n 2 -q

test-slow: $(STAMP) ## the slow end-to-end checks (marker `slow`)
	$(PY) -m pytest -q -m slow

bench: $(STAMP) ## simulator throughput -> results/bench/simulator.csv
	$(PY) -m microbot_rl.bench --out results/bench/simulator.csv

train-freespace: $(STAMP) ## train the free-space policy (~40 min on 2 cores) -> results/policies/freespace
	$(TRAIN_ENV) $(PY) -m microbot_rl.train experiment=freespace $(ARGS)

train-vessel: $(STAMP) ## train the vessel policy (~1 h on 2 cores) -> results/policies/vessels
	$(TRAIN_ENV) $(PY) -m microbot_rl.train experiment=vessels $(ARGS)

eval-lowlevel: $(STAMP) ## evaluate the shipped policies -> results/lowlevel/metrics.csv
	$(PY) -m microbot_rl.eval_lowlevel

clean: ## remove caches (keeps .venv and results/)
	rm -rf .pytest_cache .ruff_cache .hypothesis
	find . -name __pycache__ -not -path './$(VENV)/*' -exec rm -rf {} +
