"""Running a figure's stages: ``compute`` (its cases), ``aggregate``, ``plot``.

A figure module provides ``CASE`` (the dataclass its cases parse into), ``compute_case``,
``aggregate`` and ``plot``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from hydra.utils import get_method, get_object
from omegaconf import DictConfig, OmegaConf

from microbot_rl.errors import ConfigError
from microbot_rl.experiments.cases import failure_reason, parse_case

STAGES = ("compute", "aggregate", "plot", "all")


def _in_sweep() -> bool:
    return HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN


def _report(cfg: DictConfig, failed: list[str]) -> None:
    for n in failed:
        print(f"{cfg.figure_name} case {n} failed: {failure_reason(cfg.out_dir, n)}")
    sys.exit(1)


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
        schema = get_object(f"{module}.CASE")
        specs = {n: parse_case(n, OmegaConf.to_container(cfg.cases[n], resolve=True), schema) for n in names}
        compute = get_method(f"{module}.compute_case")
        failed = [n for n in names if not compute(n, specs[n], cfg)]
        # In a sweep, a failed case must not stop the other jobs: the aggregate stage that
        # follows reports it and exits non-zero. A single run exits non-zero at once.
        if failed and not _in_sweep():
            _report(cfg, failed)
    if cfg.stage in ("aggregate", "all"):
        print(get_method(f"{module}.aggregate")(cfg).to_string(index=False))
        failed = sorted(p.stem for p in Path(cfg.out_dir, "cases").glob("*.failed"))
        if failed:
            _report(cfg, failed)
    if cfg.stage in ("plot", "all"):
        get_method(f"{module}.plot")(cfg)
