"""The off-policy algorithms a low-level policy can be trained with, by config name.

``algo=ddpg_her`` (the paper's, the default), ``algo=td3_her`` and ``algo=sac_her`` select
one of :data:`ALGORITHMS`; every one learns from SB3's ``HerReplayBuffer`` with the same
features extractor, so runs differ only in the algorithm. With a ``guide`` (guided exploration,
:class:`GuidedExploration`) the same algorithms come from :data:`GUIDED`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import numpy as np
from stable_baselines3 import DDPG, SAC, TD3
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy, ContinuousCritic
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.td3.policies import MultiInputPolicy as TD3MultiInputPolicy

from microbot_rl.errors import ConfigError

#: Algorithm classes by ``algo.name``.
ALGORITHMS: dict[str, type[OffPolicyAlgorithm]] = {"ddpg": DDPG, "td3": TD3, "sac": SAC}


class ExplorationGuide(Protocol):
    """What :class:`GuidedExploration` asks each control step (the guide itself is a
    controller's, e.g. :class:`microbot_rl.control.guide.SensedGuide`, given to training)."""

    guided_steps: int

    def targets(self, position: np.ndarray, goal: np.ndarray, scene_of: Callable[[int], Any]) -> np.ndarray:
        """Per env the target to act for this step ``(n_envs, 3)``, NaN to act for its goal."""
        ...


class GuidedExploration:
    """Mixed into an off-policy algorithm: where :attr:`guide` names a target for an env, the
    env's action this step is the actor's for that target (deterministic), not the noisy one
    for the episode's goal; the transition is stored with the episode's goal as usual, so
    guided steps are ordinary off-policy data. Before ``learning_starts``, and with no guide,
    actions are the algorithm's own. The guide is not saved with the model: training attaches
    it from the config (``guide``) on every start and resume."""

    guide: ExplorationGuide | None = None

    def _sample_action(self, learning_starts: int, action_noise=None, n_envs: int = 1) -> tuple[np.ndarray, np.ndarray]:
        action, buffer_action = super()._sample_action(learning_starts, action_noise, n_envs)
        if self.guide is None or self.num_timesteps < learning_starts:
            return action, buffer_action
        obs = self._last_obs
        targets = self.guide.targets(obs["achieved_goal"], obs["desired_goal"], self._scene_of)
        guided = np.isfinite(targets[:, 0])
        if guided.any():
            shown = {k: v.copy() for k, v in obs.items()}
            shown["desired_goal"][guided] = targets[guided]
            unscaled, _ = self.predict(shown, deterministic=True)
            scaled = self.policy.scale_action(unscaled)
            buffer_action[guided] = scaled[guided]
            action[guided] = self.policy.unscale_action(scaled)[guided]
        self.logger.record("guide/guided_steps", self.guide.guided_steps)
        return action, buffer_action

    def _scene_of(self, i: int):
        return self.env.get_attr("scene", [i])[0]

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "guide"]


class GuidedDDPG(GuidedExploration, DDPG):
    """DDPG with :class:`GuidedExploration`."""


class GuidedTD3(GuidedExploration, TD3):
    """TD3 with :class:`GuidedExploration`."""


class GuidedSAC(GuidedExploration, SAC):
    """SAC with :class:`GuidedExploration`."""


#: The guided algorithm classes by ``algo.name`` (a run with a ``guide``).
GUIDED: dict[str, type[OffPolicyAlgorithm]] = {"ddpg": GuidedDDPG, "td3": GuidedTD3, "sac": GuidedSAC}


def algorithm_class(name: str, guided: bool = False) -> type[OffPolicyAlgorithm]:
    """The algorithm of ``algo.name`` (with ``guided``: its :class:`GuidedExploration` form)."""
    if name not in ALGORITHMS:
        raise ConfigError("algo.name", name, f"one of {sorted(ALGORITHMS)}")
    return (GUIDED if guided else ALGORITHMS)[name]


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
