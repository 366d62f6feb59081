"""RL Baselines3 Zoo hyperparameters for the registered env ids, made from ``conf/``.

``hyperparams/<algo>.py`` (the zoo's Python config format: a module-level ``hyperparams``
dict keyed by env id) calls :func:`zoo_hyperparams`, so the zoo trains with exactly the
algorithm, HER, features extractor, network, noise and curriculum of ``microbot-train``
(``conf/train.yaml`` with ``algo=<algo>_her``), and a change to ``conf/`` reaches both::

    python -m rl_zoo3.train --algo ddpg --env microbot_rl/VesselNav-v0 \\
        --gym-packages microbot_rl -conf hyperparams/ddpg.py \\
        --env-kwargs noise:False --eval-env-kwargs noise:True

``--env-kwargs noise:False`` trains in the authors' noise-free world, as ``microbot-train``
does (``physics.noise: false``); the registered ids default to Brownian noise on, the physics
every evaluation uses, so the zoo's evaluations (``--eval-env-kwargs``, ``rl_zoo3.enjoy``)
keep it. What the zoo does its own way: its ``EvalCallback`` (``--eval-freq``) instead of the
validation-map learning curve, its checkpoints, and the environment from ``gymnasium.make``
(the registered defaults: authors' training mixture, 100-step episodes). The features
extractor is the class :class:`~microbot_rl.nav.features.VoxelTargetExtractor`; the zoo's
``config.yml`` names it by its import path (``!!python/name:microbot_rl.nav.features...``).
"""

from __future__ import annotations

from typing import Any

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from microbot_rl.locations import CONFIG_DIR
from microbot_rl.nav.algorithms import algorithm_kwargs, uses_action_noise
from microbot_rl.nav.callbacks import CurriculumCallback

#: Env id -> the ``conf/env`` option whose training hyperparameters it takes (the same factory
#: and defaults, except the network env, which shares the vessels' observation and action).
ZOO_ENVS = {
    "microbot_rl/FreeSpaceNav-v0": "freespace",
    "microbot_rl/VesselNav-v0": "vessels",
    # the vessel training's hyperparameters (same observation, action and reward) in networks
    "microbot_rl/VesselNetworkNav-v0": "vessels",
}


def training_config(algo: str, env: str) -> DictConfig:
    """``conf/train.yaml`` with ``algo=<algo>_her env=<env>``, composed outside a Hydra run
    (clears a previously initialised global Hydra, as a standalone compose must)."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return compose("train", overrides=[f"algo={algo}_her", f"env={env}"])


def zoo_hyperparams(algo: str) -> dict[str, dict[str, Any]]:
    """The zoo's ``hyperparams`` for ``algo`` (``ddpg``, ``td3`` or ``sac``): one entry per
    registered env id."""
    from microbot_rl.nav.agent import policy_kwargs

    out = {}
    for env_id, env in ZOO_ENVS.items():
        cfg = training_config(algo, env)
        a = OmegaConf.to_container(cfg.algo, resolve=True)
        her = a["her"]
        if her.pop("n_steps", 1) != 1 or her.pop("held_share", 0.0) != 0:
            raise ValueError(f"{env_id}: the zoo's HerReplayBuffer has one-step, uniform replay")
        her.pop("held_step", None)
        params: dict[str, Any] = {
            "n_timesteps": int(cfg.total_timesteps),
            "policy": "MultiInputPolicy",
            "replay_buffer_class": "HerReplayBuffer",  # the zoo evaluates this name
            "replay_buffer_kwargs": dict(a["her"]),
            "policy_kwargs": policy_kwargs(cfg),
            **algorithm_kwargs(a),
            "callback": [{f"{CurriculumCallback.__module__}.CurriculumCallback": OmegaConf.to_container(cfg.curriculum)}],
        }
        if uses_action_noise(a["name"]) and a.get("noise"):
            params["action_noise"] = instantiate(cfg.algo.noise, seed=int(cfg.seed))
        out[env_id] = params
    return out


__all__ = ["ZOO_ENVS", "training_config", "zoo_hyperparams"]
