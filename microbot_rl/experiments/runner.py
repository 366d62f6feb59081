"""Running a figure's stages: ``compute`` (its cases), ``aggregate``, ``plot``."""

from __future__ import annotations

import sys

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
