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

.PHONY: help install test test-slow lint bench bench-training clean train-freespace train-vessel eval-lowlevel \
	figures fig2 fig3 fig4 lookahead train-robust
# A figure: its cases as parallel Hydra jobs (joblib, 2 workers), then aggregate, then plot.
cases = $(shell $(PY) -c "from omegaconf import OmegaConf as O; print(','.join(O.load('conf/figure/$(1).yaml').cases))" 2>/dev/null)
define figure
	NUMBA_NUM_THREADS=1 $(PY) -m microbot_rl.cli.reproduce -m figure=$(1) stage=compute case=$(call cases,$(1)) hydra/launcher=local $(ARGS)
	$(PY) -m microbot_rl.cli.reproduce figure=$(1) stage=aggregate $(ARGS)
	$(PY) -m microbot_rl.cli.reproduce figure=$(1) stage=plot $(ARGS)
endef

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
	$(PY) -m microbot_rl.cli.bench --out results/bench/simulator.csv

bench-training: $(STAMP) ## DDPG+HER gradient steps/s vs batch, threads, allocator -> results/bench/training.csv
	$(PY) -m microbot_rl.cli.bench_training --out results/bench/training.csv

train-freespace: $(STAMP) ## train the free-space policy (~60 min on one core) under outputs/ (ARGS=ship=true to ship)
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=freespace $(ARGS)

train-vessel: $(STAMP) ## train the vessel policies (from scratch; fine-tuned from free space) under outputs/
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=vessels $(ARGS)
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=vessels_finetune $(ARGS)

train-robust: $(STAMP) ## the robust vessel policies, DDPG (warm start) and TD3 side by side, one core each
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=vessels_robust $(ARGS) & \
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=vessels_robust_td3 $(ARGS); wait

eval-lowlevel: $(STAMP) ## evaluate the shipped policies -> results/lowlevel/metrics.csv
	$(PY) -m microbot_rl.cli.eval_lowlevel

fig2: $(STAMP) ## Fig. 2 (free space) -> results/fig2/
	$(call figure,fig2)

fig3: $(STAMP) ## Fig. 3 (vessels, baselines) -> results/fig3/
	$(call figure,fig3)

fig4: $(STAMP) ## Fig. 4 (patrol, baselines) -> results/fig4/
	$(call figure,fig4)

lookahead: $(STAMP) ## choose Algorithm 1's d_s per vessel and for the patrol on validation maps -> results/lookahead*/
	$(call figure,lookahead)
	NUMBA_NUM_THREADS=1 $(PY) -m microbot_rl.cli.reproduce -m figure=lookahead_patrol stage=compute case=$(call cases,lookahead_patrol) hydra/launcher=local $(ARGS)
	$(PY) -m microbot_rl.cli.reproduce figure=lookahead_patrol stage=aggregate $(ARGS)   # a table, no figure

figures: fig2 fig3 fig4 ## all figures from the shipped policies

clean: ## remove caches (keeps .venv and results/)
	rm -rf .pytest_cache .ruff_cache .hypothesis
	find . -name __pycache__ -not -path './$(VENV)/*' -exec rm -rf {} +
