"""Loading a trained (shipped) policy with the sensor and physics it was trained with (its SB3
model file, ``model.zip``: :func:`microbot_rl.nav.export.export_model_zip`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from microbot_rl.errors import CheckpointError
from microbot_rl.nav.devices import check_device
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


def _policy_files(path: str | Path) -> tuple[Path, Path]:
    """``policy.pt`` and the ``config.yaml`` beside it, for a directory or a ``.pt`` path."""
    path = Path(path)
    policy_pt = path / "policy.pt" if path.is_dir() or not path.suffix else path
    config = policy_pt.parent / "config.yaml"
    for f in (policy_pt, config):
        if not f.is_file():
            raise CheckpointError(f"policy file {f} does not exist")
    return policy_pt, config


def load_policy(path: str | Path, device: str = "auto") -> LoadedPolicy:
    """Load ``policy.pt`` and the ``config.yaml`` beside it (a shipped or run directory).

    :param device: torch device (:data:`~microbot_rl.nav.devices.DEVICES`; ``auto``: the GPU when present)
    :raises ConfigError: for a bad ``device``
    :raises CheckpointError: if either file is missing or unreadable
    """
    from omegaconf import OmegaConf

    from microbot_rl.nav.algorithms import policy_class

    device = check_device("device", device)
    policy_pt, cfg_path = _policy_files(path)
    try:
        cfg = OmegaConf.load(cfg_path)
        model = policy_class(cfg.algo.get("name", "ddpg")).load(policy_pt, device=device)
        sensor = VoxelSensor(int(cfg.sensor.size), float(cfg.sensor.voxel_width))
        phys = {k: v for k, v in OmegaConf.to_container(cfg.physics).items() if k != "_target_"}
        physics = RobotParams(**phys)
    except Exception as e:
        raise CheckpointError(f"policy {policy_pt} is corrupt or incomplete: {e}") from e
    return LoadedPolicy(model, sensor, physics)


__all__ = ["LoadedPolicy", "load_policy"]
