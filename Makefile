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

.PHONY: help install test test-slow lint bench bench-placement bench-training bench-figures clean train-freespace train-vessel eval-lowlevel validate \
	figures fig2 fig3 fig4 lookahead recovery train-robust train-memory
# A figure: its cases as parallel Hydra jobs (joblib, 2 workers), then aggregate, then plot.
cases = $(shell $(PY) -c "from omegaconf import OmegaConf as O; print(','.join(O.load('conf/figure/$(1).yaml').cases))" 2>/dev/null)
define figure
	NUMBA_NUM_THREADS=1 $(PY) -m microbot_rl.cli.reproduce -m figure=$(1) stage=compute case=$(call cases,$(1)) hydra/launcher=local $(ARGS)
	$(PY) -m microbot_rl.cli.reproduce figure=$(1) stage=aggregate $(ARGS)
	$(PY) -m microbot_rl.cli.reproduce figure=$(1) stage=plot $(ARGS)
endef

help: ## list the targets
	@grep -hE '^[a-zA-Z0-9_-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  %-18s %s\n", $$1, $$2}'

LOCK := requirements.lock
# TORCH_INDEX=<index URL>: take torch (the lock's version) from that index first, e.g. its CPU
# or a CUDA build; the lock then keeps it (README, "Dependencies").
TORCH_INDEX ?=
$(STAMP): pyproject.toml $(LOCK)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(if $(TORCH_INDEX),$(PY) -m pip install -q "$$(grep -E '^torch==' $(LOCK))" --index-url $(TORCH_INDEX))
	$(PY) -m pip install -q -r $(LOCK)
	$(PY) -m pip install -q -e . --no-deps
	touch $(STAMP)

install: $(STAMP) ## create .venv and install the package with the exact versions of requirements.lock

lint: $(STAMP) ## ruff lint and format check (fails on any error or on a '# fmt: skip')
	$(PY) -m ruff check microbot_rl tests
	$(PY) -m ruff format --check microbot_rl tests
	@! grep -rnE '# fmt: (skip|off)' microbot_rl tests || { echo 'lint: the formatter owns the layout; remove the fmt: skip / fmt: off above'; exit 1; }

test: lint ## lint, then the default test suite (sets up .venv on a fresh machine)
	$(PY) -m pytest -n 2 --dist worksteal -q

test-slow: $(STAMP) ## the slow end-to-end checks (marker `slow`)
	$(PY) -m pytest -q -m slow

.PHONY: test-install
test-install: $(STAMP) ## build the wheel, install it in a venv outside the repo, run every command there (~2 min)
	$(PY) -m pytest -q -n 0 -m "slow or not slow" tests/test_install.py

bench: $(STAMP) ## simulator throughput -> results/bench/simulator.csv
	$(PY) -m microbot_rl.cli.bench --out results/bench/simulator.csv

bench-placement: $(STAMP) ## RBC placement times (sequential, packed hematocrit) on one core -> results/bench/placement.csv
	NUMBA_NUM_THREADS=1 $(PY) -m microbot_rl.cli.bench_placement --out results/bench/placement.csv

bench-training: $(STAMP) ## DDPG+HER gradient steps/s vs batch, threads, allocator -> results/bench/training.csv
	$(PY) -m microbot_rl.cli.bench_training --out results/bench/training.csv

bench-figures: $(STAMP) ## run and time make fig2 ... movies (what make paper runs) -> results/bench/figures.csv
	$(PY) -m microbot_rl.cli.bench_figures --out results/bench/figures.csv $(TARGETS)

train-freespace: $(STAMP) ## train the free-space policy (~60 min on one core) under outputs/ (ARGS=ship=true to ship)
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=freespace $(ARGS)

train-vessel: $(STAMP) ## train the vessel policies (from scratch; fine-tuned from free space) under outputs/
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=vessels $(ARGS)
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=vessels_finetune $(ARGS)

train-robust: $(STAMP) ## the robust vessel policies, DDPG (warm start) and TD3 side by side, one core each
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=vessels_robust $(ARGS) & \
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=vessels_robust_td3 $(ARGS); wait

train-memory: $(STAMP) ## the figure policy: vessels_robust with motion memory (~55 min), then continued without noise (40 min), one core
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=ablation/vessels_robust_memory ship=true $(ARGS) && \
	$(TRAIN_ENV) $(PY) -m microbot_rl.cli.train experiment=vessels_robust_memory_still ship=true $(ARGS)

eval-lowlevel: $(STAMP) ## evaluate the shipped policies -> results/lowlevel/metrics.csv (ablation rows: kept unless trained)
	NUMBA_NUM_THREADS=1 $(PY) -m microbot_rl.cli.eval_lowlevel

validate: $(STAMP) ## model selection: the candidate vessel policies on validation maps -> results/lowlevel/validation.csv (ablation rows: kept unless trained)
	NUMBA_NUM_THREADS=1 $(PY) -m microbot_rl.cli.eval_lowlevel --config-name eval_validation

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

recovery: $(STAMP) ## choose the recovery rule on top of Algorithm 1 on validation maps -> results/recovery/
	$(call figure,recovery)

figures: fig2 fig3 fig4 ## all figures from the shipped policies

# The locks: exact versions for CPython 3.11 on Linux x86_64, resolved against torch's CPU wheel
# (so no CUDA libraries) and written `torch==X`, which pip matches with any build of X. `make lock`
# keeps the pins that pyproject.toml's ranges still allow (ARGS=--upgrade to refresh them); the
# cluster and zoo locks are resolved with the main lock as constraints, so they change none of its
# versions (`pip install -r requirements-zoo.lock` adds the RL Zoo).
CLUSTER_LOCK := requirements-cluster.lock
ZOO_LOCK := requirements-zoo.lock
DOCS_LOCK := requirements-docs.lock
TORCH_FIND_LINKS ?= $(or $(PIP_FIND_LINKS),https://download.pytorch.org/whl/cpu/torch/)
COMPILE = $(VENV)/bin/uv pip compile -q pyproject.toml --python-version 3.11 \
	--python-platform x86_64-manylinux_2_28 --find-links $(TORCH_FIND_LINKS) \
	--custom-compile-command 'make lock' $(ARGS)

.PHONY: lock test-cluster
LOCKS := $(LOCK) $(CLUSTER_LOCK) $(ZOO_LOCK) $(DOCS_LOCK)
lock: $(STAMP) ## re-resolve requirements*.lock from pyproject.toml
	# uv keeps the pins it finds in the locks: hand it back the CPU build it resolved.
	sed -i -E 's/^(torch==[0-9.]+)$$/\1+cpu/' $(wildcard $(LOCKS))
	$(COMPILE) --extra dev -o $(LOCK)
	$(COMPILE) --extra dev --extra cluster -c $(LOCK) -o $(CLUSTER_LOCK)
	$(COMPILE) --extra dev --extra zoo -c $(LOCK) -o $(ZOO_LOCK)
	$(COMPILE) --extra dev --extra docs -c $(LOCK) -o $(DOCS_LOCK)
	sed -i -E 's/^(torch==[^+ ]+)\+cpu/\1/' $(LOCKS)

# --no-deps: the lock is complete, and pip would refuse its one override (pyproject's [tool.uv]).
$(VENV)/.installed-cluster: $(STAMP) $(CLUSTER_LOCK)
	$(PY) -m pip install -q --no-deps -r $(CLUSTER_LOCK)
	touch $@

test-cluster: $(VENV)/.installed-cluster ## install .[cluster]; Ray and submitit sweeps here must equal joblib's
	$(PY) -m pytest -q -n 0 -m cluster tests/test_cluster.py

.PHONY: movies
# Movies S1-S4 replay the committed trajectories of Figs. 2-4 (results/fig*/plot_data/): no
# simulation, so they need those files, which `make fig2 fig3 fig4` rewrite.
MOVIE_DATA := results/fig2/plot_data/trajectories.csv results/fig3/plot_data/trajectories.csv \
	results/fig4/plot_data/trajectories.csv
movies: $(STAMP) $(MOVIE_DATA) ## Movies S1-S4 from the saved trajectories of Figs. 2-4 -> results/movies/
	$(call figure,movies)

.PHONY: figS4 figS5 figS6
figS4: $(STAMP) ## Fig. S4 (the free-space policy at turning radius 1, 2, 4 a, rescaled and plain) -> results/figS4/
	$(call figure,figS4)

figS5: $(STAMP) ## Fig. S5 (free-space lattice in a uniform flow, remapped and plain) -> results/figS5/
	$(call figure,figS5)

figS6: $(STAMP) ## Fig. S6 (R50 vessel with RBCs in a uniform flow, remapped and plain, 5 maps) -> results/figS6/
	$(call figure,figS6)

.PHONY: fig5 held fig5-candidates
fig5: $(STAMP) ## Fig. 5 (t-SNE of the critic, V against the shortest-path V_est; toy and R50 10 %) -> results/fig5/
	$(call figure,fig5)

held: $(STAMP) ## the critic where robots are held behind cells (V against the return that followed) -> results/held/ (ablation rows: kept unless trained)
	$(call figure,held)

fig5-candidates: $(STAMP) ## Fig. 5's V against V_est for candidate policies, all states and behind RBCs -> results/fig5_candidates/ (ablation rows: kept unless trained)
	$(call figure,fig5_candidates)

.PHONY: fig-network
# Beyond the paper: its cases (12: 4 controllers x 3 hematocrits; a learned policy not shipped
# yet is skipped with a warning) as parallel jobs, then Movie S5 from its saved trajectories.
# Not in `make paper` (whose targets are the paper's figures; 20 min more on 2 cores).
fig-network: $(STAMP) ## the network figure: delivery in held-out vessel networks with flow and hematocrit, and Movie S5 -> results/fig_network/
	$(call figure,fig_network)
	$(call figure,movie_network)

.PHONY: network-example
network-example: $(STAMP) ## the example vessel network file and its figure -> microbot_rl/data/networks/, results/networks/
	$(PY) -m microbot_rl.experiments.network_example

.PHONY: export-policies view zoo-enjoy
export-policies: $(STAMP) ## write model.zip (SB3's model file: DDPG.load, the RL Zoo; a pickle, not in git) beside each shipped policy.safetensors
	$(PY) -m microbot_rl.cli.export_model $(wildcard results/policies/*)

FIG ?= fig3
CASE ?= R50_f10
view: $(STAMP) ## interactive 3-D HTML of a figure case (FIG=fig3 CASE=R50_f10) -> outputs/view/
	$(PY) -m microbot_rl.view figure=$(FIG) case=$(CASE)

# rl_zoo3.enjoy --exp-id -1 reads <folder>/<algo>/<env id, its '/' written '-'>.zip.
POLICY ?= vessels_robust
ZOO_ALGO ?= ddpg
ZOO_ENV ?= VesselNav-v0
# The registered env as it is: Brownian noise on, the physics of every table under results/;
# ZOO_ENV_KWARGS=noise:False replays in the authors' noise-free training world instead.
ZOO_ENV_KWARGS ?=
zoo-enjoy: $(STAMP) ## replay a shipped policy with rl_zoo3.enjoy, noise on (POLICY=, ZOO_ALGO=, ZOO_ENV=, ZOO_ENV_KWARGS=; needs .[zoo])
	$(PY) -m microbot_rl.cli.export_model results/policies/$(POLICY) --out outputs/zoo/$(ZOO_ALGO)/microbot_rl-$(ZOO_ENV).zip
	$(PY) -m rl_zoo3.enjoy --algo $(ZOO_ALGO) --env microbot_rl/$(ZOO_ENV) --gym-packages microbot_rl \
		-f outputs/zoo --exp-id -1 --no-render --deterministic -n 1000 $(if $(ZOO_ENV_KWARGS),--env-kwargs $(ZOO_ENV_KWARGS))

.PHONY: figure-variants fig3-variants fig4-variants
# The variant rows of Figs. 3 and 4 (the recovery rule, the previous policy vessels_finetune) on
# the figures' maps: their own tables, each row beside the figure's (run after fig3 fig4).
figure-variants: fig3-variants fig4-variants ## Figs. 3, 4 variants on the figure maps -> results/fig{3,4}_variants/

fig3-variants: $(STAMP) ## Fig. 3 variants (recovery rule, vessels_finetune) -> results/fig3_variants/
	$(call figure,fig3_variants)

fig4-variants: $(STAMP) ## Fig. 4 variants (recovery rule, vessels_finetune) -> results/fig4_variants/
	$(call figure,fig4_variants)

.PHONY: paper
# Everything in the README's paper-vs-ours table, in this order (make builds prerequisites left to
# right): the variant tables read the figures' tables, the movies replay the trajectories of fig2-4.
paper: figures figure-variants fig5 figS4 figS5 figS6 movies ## Figs. 2-5, S4-S6, the variant rows and Movies S1-S4 from the shipped policies

.PHONY: results docs
results: $(STAMP) ## docs/results.md and the README's summary from results/*/metrics.csv (tests/test_results_page.py checks them)
	$(PY) -m microbot_rl.cli.results

# The docs site (Material for MkDocs + mkdocstrings): the `docs` extra, pinned in requirements-docs.lock
# (resolved with requirements.lock as constraints, like the cluster lock), installed without deps.
$(VENV)/.installed-docs: $(STAMP) $(DOCS_LOCK)
	$(PY) -m pip install -q --no-deps -r $(DOCS_LOCK)
	touch $@

docs: $(VENV)/.installed-docs ## build the documentation site into site/ (mkdocs build --strict: a warning fails)
	NO_MKDOCS_2_WARNING=1 $(PY) -m mkdocs build --strict

clean: ## remove caches (keeps .venv and results/)
	rm -rf .pytest_cache .ruff_cache .hypothesis
	find . -name __pycache__ -not -path './$(VENV)/*' -exec rm -rf {} +
