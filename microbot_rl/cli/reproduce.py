"""Reproduce a figure of the paper: ``python -m microbot_rl.cli.reproduce figure=fig4 stage=...``.

Stages: ``compute`` runs the figure's cases (one case with ``case=<name>``; a Hydra multirun
``-m case=a,b,c`` runs them as parallel jobs), ``aggregate`` turns the finished cases into
``results/<fig>/metrics.csv`` without recomputing anything, ``plot`` draws the figure from the
saved data only, and ``all`` does the three in turn.
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from microbot_rl.cli._checkout import exit_unless_checkout_files
from microbot_rl.experiments.runner import run
from microbot_rl.locations import CONFIG_DIR


@hydra.main(config_path=str(CONFIG_DIR), config_name="reproduce", version_base="1.3")
def main(cfg: DictConfig) -> None:
    if cfg.stage in ("compute", "all"):  # the figure's policies (aggregate and plot read its own results)
        exit_unless_checkout_files(cfg)
    run(cfg)


if __name__ == "__main__":
    main()
