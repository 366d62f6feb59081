"""The trained low-level policy as a batched controller."""

from __future__ import annotations

import numpy as np
import torch
from stable_baselines3.common.policies import BasePolicy

from microbot_rl.errors import check_int
from microbot_rl.nav.observation import MotionHistory, build_observation, history_length
from microbot_rl.nav.policy import LoadedPolicy
from microbot_rl.world.robot import RobotParams


class LearnedController:
    """The trained low-level policy (a :class:`LoadedPolicy` or an SB3 policy).

    A policy with memory (an observation space with a ``history`` key) gets each robot's
    :class:`~microbot_rl.nav.observation.MotionHistory`, kept here from the positions it is
    shown and the actions it returned: :meth:`reset` starts a new batch (the rollout calls it),
    and a batch of another size starts one too.

    :param policy: the policy
    :param physics: the episodes' robot parameters (their ``v_sp t_c`` is the history's unit);
        default: a loaded policy's training physics
    """

    needs_voxels = True

    def __init__(self, policy: LoadedPolicy | BasePolicy, physics: RobotParams | None = None) -> None:
        self.policy = policy
        k = history_length(getattr(policy, "model", policy).observation_space)
        physics = physics or getattr(policy, "physics", None) or RobotParams()
        self.history = MotionHistory(k, physics.step_length) if k else None
        self._last_actions: np.ndarray | None = None

    def reset(self, pos: np.ndarray) -> None:
        if self.history is not None:
            self.history.reset(pos)
        self._last_actions = None

    def observe(self, pos, ori, voxels, targets) -> dict[str, np.ndarray]:
        """The observation the policy acts on (recording the robots' last step first)."""
        if self.history is None:
            return build_observation(pos, ori, voxels, targets)
        if self.history.n_robots != len(pos) or self._last_actions is None:
            self.history.reset(pos)
        else:
            self.history.record(pos, self._last_actions)
        return build_observation(pos, ori, voxels, targets, self.history)

    def act(self, pos, ori, voxels, targets):
        actions, _ = self.policy.predict(self.observe(pos, ori, voxels, targets), deterministic=True)
        self._last_actions = np.clip(actions, -1.0, 1.0)
        return actions


class CriticSearchController(LearnedController):
    """The trained policy, its action picked by its own critic: among the actor's action and
    a ``grid x grid`` lattice over the action square, the one of highest ``Q(s, a)`` (the
    smallest over the critics for TD3 and SAC). The actor of DDPG follows the gradient of
    ``Q`` and can settle where a robot pushes against an RBC that a turn would clear; the
    search reads the same critic globally. Deterministic: the lattice is fixed.

    :param policy: a :class:`LoadedPolicy` (or an SB3 actor-critic policy) with a ``critic``
    :param grid: lattice points per action axis (``grid**2 + 1`` candidates a robot a step)
    :param margin: a lattice action replaces the actor's only if its ``Q`` is higher by more
        than this (return units, about control steps); 0: the plain maximum
    """

    def __init__(self, policy: LoadedPolicy | BasePolicy, grid: int = 9, margin: float = 0.0) -> None:
        super().__init__(policy)
        self.model = getattr(policy, "model", policy)
        if getattr(self.model, "critic", None) is None:
            raise ValueError("CriticSearchController needs a policy with a critic")
        self.grid = check_int("CriticSearchController: grid", grid, 2, argument=True)
        self.margin = margin
        axis = torch.linspace(-1.0, 1.0, self.grid)
        self.lattice = torch.cartesian_prod(axis, axis)
        # a loaded policy's sensor and training physics, so it is scored like the policy
        self.sensor = getattr(policy, "sensor", None)
        self.physics = getattr(policy, "physics", None)

    def act(self, pos, ori, voxels, targets):
        obs = self.observe(pos, ori, voxels, targets)
        model = self.model
        model.set_training_mode(False)
        with torch.no_grad():
            obs_t, _ = model.obs_to_tensor(obs)
            own = model._predict(obs_t, deterministic=True).reshape(-1, 2).to(torch.float32)
            n = own.shape[0]
            critic = model.critic
            features = critic.extract_features(obs_t, critic.features_extractor)
            cand = torch.cat([own[:, None], self.lattice.to(own)[None].expand(n, -1, -1)], 1)
            k = cand.shape[1]
            qin = torch.cat([features.repeat_interleave(k, 0), cand.reshape(n * k, 2)], 1)
            q = torch.stack([qf(qin) for qf in critic.q_networks], 0).amin(0).reshape(n, k)
            i = q.argmax(1)
            i = torch.where(q[torch.arange(n), i] > q[:, 0] + self.margin, i, torch.zeros_like(i))
            best = cand[torch.arange(n), i]
        self._last_actions = best.cpu().numpy().astype(np.float32)
        return self._last_actions
