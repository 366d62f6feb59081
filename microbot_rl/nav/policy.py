"""Loading a trained (shipped) policy with the sensor and physics it was trained with, and
exporting it as an SB3 model file (``model.zip``) that ``DDPG.load`` / ``TD3.load`` /
``SAC.load`` and the RL Zoo open."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from microbot_rl.errors import CheckpointError, ConfigError
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.voxel_sensor import VoxelSensor

#: Torch devices a config may name; ``auto`` is the GPU when one is present, else the CPU.
DEVICES = "cpu, auto, mps, cuda or cuda:<index>"
_DEVICE = re.compile(r"cpu|auto|mps|cuda(:\d+)?")


def is_device(value: object) -> bool:
    """Whether ``value`` names a device of :data:`DEVICES`."""
    return isinstance(value, str) and _DEVICE.fullmatch(value) is not None


def check_device(field: str, value: object) -> str:
    """``value`` if it names a device of :data:`DEVICES`.

    :raises ConfigError: naming ``field`` (the dotted config key) otherwise
    """
    if not is_device(value):
        raise ConfigError(field, value, DEVICES)
    return str(value)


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

    :param device: torch device (:data:`DEVICES`; ``auto``: the GPU when present)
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


def export_model_zip(path: str | Path, out: str | Path | None = None) -> Path:
    """Write a policy directory's ``policy.pt`` as an SB3 model file (default: ``model.zip``
    beside it) that ``DDPG.load`` / ``TD3.load`` / ``SAC.load`` open without an environment.

    The agent is rebuilt from ``config.yaml`` exactly as training builds it
    (:func:`~microbot_rl.nav.training.build_model`: features extractor, heads, algorithm
    hyperparameters), given the weights of ``policy.pt`` and the step count of
    ``summary.json``, and saved with SB3's own ``save``: no replay buffer, fresh optimiser
    state, so the file is about the size of ``policy.pt``. Its replay buffer class is recorded
    as ``DictReplayBuffer``, because SB3 refuses to load a ``HerReplayBuffer`` model without an
    env; to continue training with HER, pass ``env=..., replay_buffer_class=
    NStepHerReplayBuffer, replay_buffer_kwargs={**algo.her, "gamma": algo.gamma}``
    (:mod:`microbot_rl.nav.replay`) to ``load``.

    :raises CheckpointError: if ``policy.pt`` or ``config.yaml`` is missing or unreadable
    """
    from omegaconf import OmegaConf
    from stable_baselines3.common.buffers import DictReplayBuffer
    from stable_baselines3.common.vec_env import DummyVecEnv

    from microbot_rl.io import atomic_write
    from microbot_rl.nav.registration import freespace_env
    from microbot_rl.nav.training import build_model, init_weights

    policy_pt, cfg_path = _policy_files(path)
    out = policy_pt.parent / "model.zip" if out is None else Path(out)
    cfg = OmegaConf.load(cfg_path)
    sensor = VoxelSensor(int(cfg.sensor.size), float(cfg.sensor.voxel_width))
    # Any env with the policy's sensor has its observation and action spaces.
    history = int(cfg.env.get("history", 0) or 0)
    env = DummyVecEnv([lambda: freespace_env(sensor=sensor, history=history)])
    model = build_model(OmegaConf.merge(cfg, {"device": "cpu"}), env)
    init_weights(model, policy_pt, cfg.algo.get("name", "ddpg"))
    summary = policy_pt.parent / "summary.json"
    if summary.is_file():
        model.num_timesteps = int(json.loads(summary.read_text())["total_timesteps"])
    model.replay_buffer_class, model.replay_buffer_kwargs = DictReplayBuffer, {}
    return atomic_write(out, lambda tmp: model.save(tmp))


__all__ = ["DEVICES", "LoadedPolicy", "check_device", "export_model_zip", "is_device", "load_policy"]
