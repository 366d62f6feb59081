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
from microbot_rl.nav.policy import WEIGHTS, check_weights, policy_kwargs, weights_file
from microbot_rl.nav.replay import NStepHerReplayBuffer


def build_model(cfg: DictConfig, env, guided: bool = False) -> OffPolicyAlgorithm:
    """A fresh agent (``algo.name``: DDPG, TD3 or SAC) with HER, as configured (an
    asymmetric critic with ``env.critic_sensor``; ``guided``: the algorithm's
    :class:`~microbot_rl.nav.algorithms.GuidedExploration` form, its guide attached by training)."""
    a = OmegaConf.to_container(cfg.algo, resolve=True)
    name = a.get("name", "ddpg")
    noise = None
    if uses_action_noise(name) and a.get("noise"):
        noise = instantiate(cfg.algo.noise, seed=cfg.seed)
        if env.num_envs > 1:
            noise = VectorizedActionNoise(noise, env.num_envs)
    kwargs = policy_kwargs(cfg)
    asymmetric = kwargs["features_extractor_kwargs"]["critic_sensor_size"] > 0
    return algorithm_class(name, guided)(
        policy_class(name, asymmetric) if asymmetric else "MultiInputPolicy",
        env,
        action_noise=noise,
        replay_buffer_class=NStepHerReplayBuffer,
        replay_buffer_kwargs={**a["her"], "gamma": a.get("gamma", 0.99)},
        policy_kwargs=kwargs,
        seed=cfg.seed,
        device=cfg.get("device", "auto"),
        **algorithm_kwargs(a),
    )


def init_weights(model: OffPolicyAlgorithm, policy_path: Path, algo_name: str) -> None:
    """Start from a trained policy's weights (actor, critic and targets; ``policy_path``: its
    ``policy.safetensors`` or directory), e.g. fine-tuning the free-space policy on vessels;
    the replay buffer and schedules start afresh. A parent that reads fewer inputs (no motion
    memory) is widened by :func:`widened_state`.

    :raises CheckpointError: naming ``init_from`` and the file if it is missing, a pickle, or
        not a compatible policy
    """
    from safetensors.torch import load_file

    if policy_path.suffix not in ("", ".safetensors") and not policy_path.is_dir():
        raise CheckpointError(f"init_from = {policy_path}: only {WEIGHTS} (or its directory) is loaded, never a pickle")
    weights = weights_file(policy_path)
    try:
        check_weights(weights, algo_name)
        state = load_file(str(weights), device=str(model.device))
        model.policy.load_state_dict(widened_state(model.policy.state_dict(), state))
    except CheckpointError as e:
        raise CheckpointError(f"init_from = {policy_path}: {e}") from e
    except Exception as e:
        raise CheckpointError(f"init_from = {policy_path}: not a compatible policy ({e})") from e


def widened_state(target: dict[str, torch.Tensor], parent: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """``parent``'s weights for a network that reads more inputs: a dense branch's weight
    matrix that is wider than the parent's (``env.history`` adds inputs after ``[p, target]``)
    gets the parent's columns first and zeros for the new inputs, and an asymmetric critic's
    ``privileged`` branch, which no parent without one has, keeps its own initialisation (its
    readout starts at zero), so the warm-started policy and critic act exactly as the parent's
    until training uses the new inputs. Every other tensor must match in shape."""
    out = {key: value for key, value in target.items() if ".privileged." in key and key not in parent}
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
