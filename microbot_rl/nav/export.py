"""SB3's model file (``model.zip``) written on request from a policy directory's safe files
(``policy.safetensors`` and ``config.yaml`` read as data, :mod:`microbot_rl.nav.policy`).
``model.zip`` is a pickle: share the directory, write this where it is used
(``docs/policy_files.md``)."""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import OmegaConf
from stable_baselines3.common.buffers import DictReplayBuffer
from stable_baselines3.common.vec_env import DummyVecEnv

from microbot_rl.errors import CheckpointError
from microbot_rl.io import atomic_write
from microbot_rl.nav.agent import build_model
from microbot_rl.nav.policy import (
    TARGETS,
    _policy_files,
    algo_name,
    check_weights,
    config_node,
    load_weights,
    policy_critic_sensor,
    policy_history,
    policy_physics,
    policy_sensor,
    read_policy_config,
)
from microbot_rl.nav.registration import freespace_env


def export_model_zip(path: str | Path, out: str | Path | None = None) -> Path:
    """Write a policy directory's weights as an SB3 model file (default: ``model.zip`` beside
    them) that ``DDPG.load`` / ``TD3.load`` / ``SAC.load`` and the RL Zoo open without an
    environment. ``model.zip`` is a pickle: share ``policy.safetensors``, write this where it
    is used (``make export-policies``).

    The agent is rebuilt from ``config.yaml``'s values as training builds it
    (:func:`~microbot_rl.nav.agent.build_model`: features extractor, heads, algorithm
    hyperparameters, exploration noise), given the weights and the step count of
    ``summary.json``, and saved with SB3's own ``save``: no replay buffer, fresh optimiser
    state. Its replay buffer class is recorded as ``DictReplayBuffer``, because SB3 refuses to
    load a ``HerReplayBuffer`` model without an env; to continue training with HER, pass
    ``env=..., replay_buffer_class=NStepHerReplayBuffer, replay_buffer_kwargs={**algo.her,
    "gamma": algo.gamma}`` (:mod:`microbot_rl.nav.replay`) to ``load``.

    :raises CheckpointError: naming the file if the weights or ``config.yaml`` are missing,
        unreadable or refused
    """

    weights, config = _policy_files(path)
    out = weights.parent / "model.zip" if out is None else Path(out)
    cfg = read_policy_config(config)
    name, sensor = algo_name(cfg, config), policy_sensor(cfg, config)
    policy_physics(cfg, config)  # the directory is checked as load_policy checks it
    algo = config_node(cfg, "algo", config)
    if algo.get("noise"):  # checked against TARGETS above: the one noise class, named here
        algo["noise"] = {"_target_": TARGETS["algo.noise"][0], **algo["noise"]}
    seed = cfg.get("seed", 0)
    if not isinstance(seed, int):
        raise CheckpointError(f"policy config {config}: seed = {seed!r} is not an integer")
    check_weights(weights, name)  # before the agent is built
    # The file holds no replay buffer, only its size: a small one is allocated (HER's takes
    # minutes for 300 k transitions) and the configured size recorded.
    buffer_size = algo.get("buffer_size", 1_000_000)
    algo["buffer_size"] = 1_000
    train_cfg = {"algo": algo, "seed": seed, "device": "cpu", **{k: config_node(cfg, k, config) for k in ("sensor", "policy")}}
    critic_sensor = policy_critic_sensor(cfg, config)
    if critic_sensor is not None:
        train_cfg["env"] = {"critic_sensor": {"size": critic_sensor.size, "voxel_width": critic_sensor.voxel_width}}
    # Any env with the policy's sensors and memory has its observation and action spaces.
    history = policy_history(cfg, config)
    env = DummyVecEnv([lambda: freespace_env(sensor=sensor, history=history, critic_sensor=critic_sensor)])
    try:
        model = build_model(OmegaConf.create(train_cfg), env)
    except Exception as e:
        raise CheckpointError(f"policy config {config}: no agent can be built from it ({type(e).__name__}: {e})") from e
    model.buffer_size = buffer_size
    load_weights(model.policy, weights, name)
    summary = weights.parent / "summary.json"
    if summary.is_file():
        model.num_timesteps = int(json.loads(summary.read_text())["total_timesteps"])
    model.replay_buffer_class, model.replay_buffer_kwargs = DictReplayBuffer, {}
    return atomic_write(out, lambda tmp: model.save(tmp))


__all__ = ["export_model_zip"]
