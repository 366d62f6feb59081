"""``microbot-make-scene world=straight world.seed=3``: place a map and save it.

The map goes to ``<out_dir>/<spec name>.npz``, the name derived from every field of the world
spec (:class:`microbot_rl.world.spec.WorldSpec`); experiments load such files through the same
cache (:func:`microbot_rl.world.maps.make_scene`).
"""

from __future__ import annotations

import hydra
from hydra.utils import instantiate
from omegaconf import DictConfig

from microbot_rl.locations import CONFIG_DIR
from microbot_rl.world.maps import make_scene


@hydra.main(config_path=str(CONFIG_DIR), config_name="make_scene", version_base="1.3")
def main(cfg: DictConfig) -> None:
    scene = make_scene(instantiate(cfg.world), cfg.out_dir)
    print(f"{scene.name()}.npz in {cfg.out_dir}: {scene.n_rbc} RBCs, fraction {scene.rbc_fraction():.4f}")


if __name__ == "__main__":
    main()
