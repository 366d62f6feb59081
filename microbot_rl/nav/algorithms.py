"""The off-policy algorithms a low-level policy can be trained with, by config name.

``algo=ddpg_her`` (the paper's, the default), ``algo=td3_her`` and ``algo=sac_her`` select
one of :data:`ALGORITHMS`; every one learns from SB3's ``HerReplayBuffer`` with the same
features extractor, so runs differ only in the algorithm.
"""

from __future__ import annotations

from typing import Any

from stable_baselines3 import DDPG, SAC, TD3
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy

from microbot_rl.errors import ConfigError

#: Algorithm classes by ``algo.name``.
ALGORITHMS: dict[str, type[OffPolicyAlgorithm]] = {"ddpg": DDPG, "td3": TD3, "sac": SAC}


def algorithm_class(name: str) -> type[OffPolicyAlgorithm]:
    if name not in ALGORITHMS:
        raise ConfigError("algo.name", name, f"one of {sorted(ALGORITHMS)}")
    return ALGORITHMS[name]


def policy_class(name: str) -> type[BasePolicy]:
    """The SB3 policy class of algorithm ``name`` (:func:`microbot_rl.nav.policy.build_policy` builds it)."""
    return algorithm_class(name).policy_aliases["MultiInputPolicy"]


def uses_action_noise(name: str) -> bool:
    """SAC explores through its stochastic policy; DDPG and TD3 need action noise."""
    return algorithm_class(name) is not SAC


def algorithm_kwargs(algo: dict[str, Any]) -> dict[str, Any]:
    """The constructor arguments of ``algo`` (a plain dict of the ``algo`` config) that are not
    handled by training itself (name, noise, HER settings)."""
    return {k: v for k, v in algo.items() if k not in ("name", "noise", "her")}
