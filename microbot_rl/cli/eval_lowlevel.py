"""``microbot-eval`` (``make eval-lowlevel``): the shipped low-level policies on test maps.

Noise on, maps with seeds never used in training or validation, all episodes of a map stepped
in lockstep through one batched policy call. Writes ``results/lowlevel/metrics.csv``
(:func:`microbot_rl.evaluation.lowlevel.lowlevel_table`).
"""

from __future__ import annotations

from pathlib import Path

import hydra
from hydra.utils import instantiate
from omegaconf import DictConfig

from microbot_rl.evaluation.lowlevel import lowlevel_table
from microbot_rl.io import atomic_write_csv
from microbot_rl.nav.policy import load_policy


@hydra.main(config_path="../../conf", config_name="eval_lowlevel", version_base="1.3")
def main(cfg: DictConfig) -> None:
    policies = {name: load_policy(path) for name, path in cfg.policies.items()}
    table = lowlevel_table(
        policies, instantiate(cfg.cases), list(cfg.map_seeds), int(cfg.n_episodes),
        int(cfg.max_steps), float(cfg.arrival_threshold), int(cfg.seed), cfg.paths.scene_dir,
    )  # fmt: skip
    atomic_write_csv(table.round(4), Path(cfg.out))
    print(table.to_string(index=False))


if __name__ == "__main__":
    main()
