"""The trained low-level policy as a batched controller."""

from __future__ import annotations

from stable_baselines3.common.policies import BasePolicy

from microbot_rl.nav.observation import build_observation
from microbot_rl.nav.policy import LoadedPolicy


class LearnedController:
    """The trained low-level policy (a :class:`LoadedPolicy` or an SB3 policy)."""

    needs_voxels = True

    def __init__(self, policy: LoadedPolicy | BasePolicy) -> None:
        self.policy = policy

    def act(self, pos, ori, voxels, targets):
        actions, _ = self.policy.predict(
            build_observation(pos, ori, voxels, targets), deterministic=True
        )
        return actions
