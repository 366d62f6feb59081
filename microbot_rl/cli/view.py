"""``python -m microbot_rl.view figure=fig3 case=R50_f10``: an interactive 3-D HTML of one
figure case (vessel wall, RBCs, trajectories, targets) from its saved results
(:mod:`microbot_rl.experiments.view`). Writes ``outputs/view/<figure>_<case>.html`` (or
``out=<file.html>``)."""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from microbot_rl.experiments.view import write_case_html
from microbot_rl.locations import CONFIG_DIR


@hydra.main(config_path=str(CONFIG_DIR), config_name="view", version_base="1.3")
def main(cfg: DictConfig) -> None:
    print(f"view: {write_case_html(cfg)}")


if __name__ == "__main__":
    main()
