"""The off-policy algorithms a low-level policy can be trained with, by config name.

``algo=ddpg_her`` (the paper's, the default), ``algo=td3_her`` and ``algo=sac_her`` select
one of :data:`ALGORITHMS`; every one learns from SB3's ``HerReplayBuffer`` with the same
features extractor, so runs differ only in the algorithm.
"""

from __future__ import annotations

from typing import Any

from stable_baselines3 import DDPG, SAC, TD3
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy, ContinuousCritic
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.td3.policies import MultiInputPolicy as TD3MultiInputPolicy

from microbot_rl.errors import ConfigError

#: Algorithm classes by ``algo.name``.
ALGORITHMS: dict[str, type[OffPolicyAlgorithm]] = {"ddpg": DDPG, "td3": TD3, "sac": SAC}


def algorithm_class(name: str) -> type[OffPolicyAlgorithm]:
    if name not in ALGORITHMS:
        raise ConfigError("algo.name", name, f"one of {sorted(ALGORITHMS)}")
    return ALGORITHMS[name]


class AsymmetricCriticPolicy(TD3MultiInputPolicy):
    """DDPG's and TD3's policy with an asymmetric critic: the critics' (and their targets')
    features extractors are built with ``privileged=True`` and so also read the critic's own
    sensor cube (``critic_voxels``), while the actor reads only the robot's sensor, as a
    deployed policy does (Pinto et al., "Asymmetric actor critic for image-based robot
    learning", RSS 2018). Needs ``share_features_extractor=False``."""

    def make_critic(self, features_extractor: BaseFeaturesExtractor | None = None) -> ContinuousCritic:
        if features_extractor is not None:
            raise ValueError("policy.share_features_extractor must be false for an asymmetric critic (env.critic_sensor)")
        own = self.features_extractor_class(self.observation_space, **self.features_extractor_kwargs, privileged=True)
        return super().make_critic(own)


def policy_class(name: str, asymmetric: bool = False) -> type[BasePolicy]:
    """The SB3 policy class of algorithm ``name`` (:func:`microbot_rl.nav.policy.build_policy`
    builds it); ``asymmetric``: :class:`AsymmetricCriticPolicy` (DDPG and TD3 only).

    :raises ConfigError: naming ``env.critic_sensor`` for an asymmetric SAC
    """
    cls = algorithm_class(name)
    if asymmetric:
        if cls is SAC:
            raise ConfigError("env.critic_sensor", "a sensor", "null with algo.name = sac (asymmetric critics: ddpg, td3)")
        return AsymmetricCriticPolicy
    return cls.policy_aliases["MultiInputPolicy"]


def uses_action_noise(name: str) -> bool:
    """SAC explores through its stochastic policy; DDPG and TD3 need action noise."""
    return algorithm_class(name) is not SAC


def algorithm_kwargs(algo: dict[str, Any]) -> dict[str, Any]:
    """The constructor arguments of ``algo`` (a plain dict of the ``algo`` config) that are not
    handled by training itself (name, noise, HER settings)."""
    return {k: v for k, v in algo.items() if k not in ("name", "noise", "her")}
