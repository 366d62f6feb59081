"""Reproduce a figure of the paper: ``python -m microbot_rl.reproduce figure=fig4 stage=...``.

Stages: ``compute`` runs the figure's cases (one case with ``case=<name>``; a Hydra multirun
``-m case=a,b,c`` runs them as parallel jobs), ``aggregate`` turns the finished cases into
``results/<fig>/metrics.csv`` without recomputing anything, ``plot`` draws the figure from the
saved data only, and ``all`` does the three in turn.
"""

from __future__ import annotations

import sys

import hydra
import torch
from hydra.utils import get_method
from omegaconf import DictConfig

from microbot_rl.errors import ConfigError

STAGES = ("compute", "aggregate", "plot", "all")


def run(cfg: DictConfig) -> None:
    torch.set_num_threads(1)  # one job per core; sweeps run several jobs side by side
    if cfg.stage not in STAGES:
        raise ConfigError("stage", cfg.stage, f"one of {STAGES}")
    module = cfg.figure_module
    if cfg.stage in ("compute", "all"):
        names = list(cfg.cases) if cfg.case is None else [cfg.case]
        unknown = [n for n in names if n not in cfg.cases]
        if unknown:
            raise ConfigError("case", unknown[0], f"one of {list(cfg.cases)}")
        compute = get_method(f"{module}.compute_case")
        ok = [compute(name, cfg.cases[name], cfg) for name in names]
        if not all(ok) and cfg.case is not None:
            sys.exit(1)
    if cfg.stage in ("aggregate", "all"):
        print(get_method(f"{module}.aggregate")(cfg).to_string(index=False))
    if cfg.stage in ("plot", "all"):
        get_method(f"{module}.plot")(cfg)


@hydra.main(config_path="../conf", config_name="reproduce", version_base="1.3")
def main(cfg: DictConfig) -> None:
    run(cfg)


if __name__ == "__main__":
    main()
