"""``microbot-train experiment=freespace`` (also ``python -m microbot_rl.cli.train``)."""

from __future__ import annotations

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.utils import instantiate
from omegaconf import DictConfig

from microbot_rl.cli._checkout import exit_unless_checkout_files
from microbot_rl.locations import CONFIG_DIR
from microbot_rl.nav.training import train


@hydra.main(config_path=str(CONFIG_DIR), config_name="train", version_base="1.3")
def main(cfg: DictConfig) -> None:
    exit_unless_checkout_files(cfg, ["init_from"])  # a warm start from a shipped policy
    guide = instantiate(cfg.guide) if cfg.get("guide") else None  # guided exploration (conf/guide/)
    train(cfg, Path(HydraConfig.get().runtime.output_dir), guide)


if __name__ == "__main__":
    main()
