"""Place a map and save it: ``python -m microbot_rl.make_scene world=straight world.seed=3``.

The map goes to ``<out_dir>/<name>.npz`` (e.g. ``R50_H100_f10.0_seed3.npz``); experiments load
such files so they run on fixed, reproducible maps.
"""

from __future__ import annotations

from pathlib import Path

import hydra
from hydra.utils import instantiate
from omegaconf import DictConfig


@hydra.main(config_path="../conf", config_name="make_scene", version_base="1.3")
def main(cfg: DictConfig) -> None:
    scene = instantiate(cfg.world)
    path = scene.save(Path(cfg.out_dir) / f"{scene.name()}.npz")
    print(f"{path}: {scene.n_rbc} RBCs, fraction {scene.rbc_fraction():.4f}")


if __name__ == "__main__":
    main()
