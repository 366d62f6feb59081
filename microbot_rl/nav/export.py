"""Writing a policy directory's ``policy.pt`` as an SB3 model file (``model.zip``) that
``DDPG.load`` / ``TD3.load`` / ``SAC.load`` and the RL Zoo open."""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import OmegaConf
from stable_baselines3.common.buffers import DictReplayBuffer
from stable_baselines3.common.vec_env import DummyVecEnv

from microbot_rl.io import atomic_write
from microbot_rl.nav.agent import build_model, init_weights
from microbot_rl.nav.policy import _policy_files
from microbot_rl.nav.registration import freespace_env
from microbot_rl.world.voxel_sensor import VoxelSensor


def export_model_zip(path: str | Path, out: str | Path | None = None) -> Path:
    """Write a policy directory's ``policy.pt`` as an SB3 model file (default: ``model.zip``
    beside it) that ``DDPG.load`` / ``TD3.load`` / ``SAC.load`` open without an environment.

    The agent is rebuilt from ``config.yaml`` exactly as training builds it
    (:func:`~microbot_rl.nav.agent.build_model`: features extractor, heads, algorithm
    hyperparameters), given the weights of ``policy.pt`` and the step count of
    ``summary.json``, and saved with SB3's own ``save``: no replay buffer, fresh optimiser
    state, so the file is about the size of ``policy.pt``. Its replay buffer class is recorded
    as ``DictReplayBuffer``, because SB3 refuses to load a ``HerReplayBuffer`` model without an
    env; to continue training with HER, pass ``env=..., replay_buffer_class=
    NStepHerReplayBuffer, replay_buffer_kwargs={**algo.her, "gamma": algo.gamma}``
    (:mod:`microbot_rl.nav.replay`) to ``load``.

    :raises CheckpointError: if ``policy.pt`` or ``config.yaml`` is missing or unreadable
    """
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


__all__ = ["export_model_zip"]
