"""The configured agent: DDPG, TD3 or SAC with HER and the voxel-and-target features extractor,
built fresh (:func:`build_model`) or given a trained policy's weights (:func:`init_weights`).

Training (:mod:`microbot_rl.nav.training`) and the SB3 model file export
(:mod:`microbot_rl.nav.export`) both build it here, so they build the same agent.
"""

from __future__ import annotations

from pathlib import Path

import torch
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf
from stable_baselines3.common.noise import VectorizedActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from microbot_rl.errors import CheckpointError
from microbot_rl.nav.algorithms import algorithm_class, algorithm_kwargs, policy_class, uses_action_noise
from microbot_rl.nav.features import VoxelTargetExtractor
from microbot_rl.nav.replay import NStepHerReplayBuffer


def policy_kwargs(cfg: DictConfig) -> dict:
    """The SB3 ``policy_kwargs`` of ``cfg.policy``: the voxel-and-target features extractor and
    the heads (also what the RL Zoo's hyperparameters name)."""
    return {
        "features_extractor_class": VoxelTargetExtractor,
        "features_extractor_kwargs": {
            "sensor_size": int(cfg.sensor.size),
            "arch": cfg.policy.arch,
            "vector_dim": int(cfg.policy.vector_dim),
        },
        "net_arch": list(cfg.policy.net_arch),
        "share_features_extractor": bool(cfg.policy.share_features_extractor),
    }


def build_model(cfg: DictConfig, env) -> OffPolicyAlgorithm:
    """A fresh agent (``algo.name``: DDPG, TD3 or SAC) with HER, as configured."""
    a = OmegaConf.to_container(cfg.algo, resolve=True)
    name = a.get("name", "ddpg")
    noise = None
    if uses_action_noise(name) and a.get("noise"):
        noise = instantiate(cfg.algo.noise, seed=cfg.seed)
        if env.num_envs > 1:
            noise = VectorizedActionNoise(noise, env.num_envs)
    return algorithm_class(name)(
        "MultiInputPolicy",
        env,
        action_noise=noise,
        replay_buffer_class=NStepHerReplayBuffer,
        replay_buffer_kwargs={**a["her"], "gamma": a.get("gamma", 0.99)},
        policy_kwargs=policy_kwargs(cfg),
        seed=cfg.seed,
        device=cfg.get("device", "auto"),
        **algorithm_kwargs(a),
    )


def init_weights(model: OffPolicyAlgorithm, policy_path: Path, algo_name: str) -> None:
    """Start from a trained policy's weights (actor, critic and targets), e.g. fine-tuning the
    free-space policy on vessels; the replay buffer and schedules start afresh."""
    if not policy_path.is_file():
        raise CheckpointError(f"init_from = {policy_path} does not exist")
    try:
        state = policy_class(algo_name).load(policy_path, device=model.device).state_dict()
        model.policy.load_state_dict(widened_state(model.policy.state_dict(), state))
    except Exception as e:
        raise CheckpointError(f"init_from = {policy_path}: not a compatible policy ({e})") from e


def widened_state(target: dict[str, torch.Tensor], parent: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """``parent``'s weights for a network that reads more inputs: a dense branch's weight
    matrix that is wider than the parent's (``env.history`` adds inputs after ``[p, target]``)
    gets the parent's columns first and zeros for the new inputs, so the warm-started policy
    and critic act exactly as the parent's until training uses the new inputs. Every other
    tensor must match in shape."""
    out = {}
    for key, value in parent.items():
        want = target.get(key)
        if want is not None and want.ndim == 2 and value.ndim == 2 and key.endswith("vector.0.weight"):
            if want.shape[0] == value.shape[0] and want.shape[1] > value.shape[1]:
                wide = torch.zeros_like(want)
                wide[:, : value.shape[1]] = value
                value = wide
        out[key] = value
    return out


__all__ = ["build_model", "init_weights", "policy_kwargs"]
