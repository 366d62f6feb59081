"""Loading a trained (shipped) policy with the sensor and physics it was trained with."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from microbot_rl.errors import CheckpointError
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.voxel_sensor import VoxelSensor


@dataclass(frozen=True)
class LoadedPolicy:
    """A trained policy with the sensor and physics it was trained with."""

    model: object  # an SB3 MultiInputPolicy (TD3's for DDPG/TD3, SAC's for SAC)
    sensor: VoxelSensor
    physics: RobotParams  # training physics (noise as trained; evaluations turn it on)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.model.predict(observation, state, episode_start, deterministic)


def load_policy(path: str | Path) -> LoadedPolicy:
    """Load ``policy.pt`` and the ``config.yaml`` beside it (a shipped or run directory).

    :raises CheckpointError: if either is missing or unreadable
    """
    from omegaconf import OmegaConf

    from microbot_rl.nav.algorithms import policy_class

    path = Path(path)
    zip_path = path / "policy.pt" if path.is_dir() or not path.suffix else path
    cfg_path = zip_path.parent / "config.yaml"
    for f in (zip_path, cfg_path):
        if not f.is_file():
            raise CheckpointError(f"policy file {f} does not exist")
    try:
        cfg = OmegaConf.load(cfg_path)
        model = policy_class(cfg.algo.get("name", "ddpg")).load(zip_path, device="cpu")
        sensor = VoxelSensor(int(cfg.sensor.size), float(cfg.sensor.voxel_width))
        phys = {k: v for k, v in OmegaConf.to_container(cfg.physics).items() if k != "_target_"}
        physics = RobotParams(**phys)
    except Exception as e:
        raise CheckpointError(f"policy {zip_path} is corrupt or incomplete: {e}") from e
    return LoadedPolicy(model, sensor, physics)
