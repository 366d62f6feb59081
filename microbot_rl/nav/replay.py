"""HER replay with n-step targets: the critic learns from what the behaviour actually did.

With one-step targets ``r + gamma Q(s', mu(s'))`` a critic that believes the actor moves on
from ``s'`` never learns that the robot was held there for tens of steps: the next state's
value is its own optimistic guess (``make held``: about 30 return units too high where robots
are held behind RBCs). An ``n``-step target replaces the first ``n`` guesses by the rewards
the robot collected, ``sum_k gamma^k r_{t+k} + gamma^m Q(s_{t+m}, mu(s_{t+m}))`` with ``m <= n``
cut at the episode's end, so a stall shows in the target however the critic rates ``s'``.

The rewards are recomputed for each sampled goal, real or relabelled, from the stored achieved
goals (the task's reward is a function of the goals alone), so HER's relabelled samples get
correct n-step returns too. As in SB3's ``NStepReplayBuffer`` the returns are not corrected
for the behaviour's exploration noise (as in D4PG); keep ``n_steps`` small against the
noise. ``n_steps = 1`` is SB3's ``HerReplayBuffer`` unchanged.

``held_share`` draws that share of each batch from the **held** transitions, in which the robot
moved less than ``held_step`` (a; a free step is ``v_sp t_c`` = 2 a, Brownian noise alone
about 0.4 a): a robot pressed against an RBC. They are about a tenth of the states a policy
visits and the ones its critic rates worst, so they get more of the updates (an unweighted
prioritisation, as the HER goals are). ``held_share = 0`` draws uniformly, as SB3 does.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.type_aliases import DictReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

from microbot_rl.errors import ConfigError, check_range


class NStepHerReplayBuffer(HerReplayBuffer):
    """:class:`~stable_baselines3.HerReplayBuffer` whose samples carry ``n_steps``-step returns
    and their bootstrap ``discounts`` (read by SB3's DDPG, TD3 and SAC).

    :param n_steps: rewards summed before bootstrapping (``algo.her.n_steps``), 1 = one-step HER
    :param gamma: the algorithm's discount factor (``algo.gamma``); required with
        ``n_steps > 1``, where a silent default would give wrong targets for another ``gamma``
    :param held_share: share of each batch drawn from held transitions (``algo.her.held_share``)
    :param held_step: a transition is held if the robot moved less than this (a)
    """

    def __init__(
        self,
        *args: Any,
        n_steps: int = 1,
        gamma: float | None = None,
        held_share: float = 0.0,
        held_step: float = 1.0,
        **kwargs: Any,
    ) -> None:
        super().__init__(*args, **kwargs)
        self.held_share = check_range("algo.her.held_share", held_share, 0.0, 1.0)
        self.held_step = check_range("algo.her.held_step", held_step, 0.0, low_inclusive=False)
        self.held = np.zeros((self.buffer_size, self.n_envs), dtype=bool)
        self.n_steps = int(check_range("algo.her.n_steps", n_steps, 1))
        if self.n_steps > 1 and gamma is None:
            raise ConfigError("algo.gamma", None, "the algorithm's gamma, with algo.her.n_steps > 1")
        self.gamma = float(check_range("algo.gamma", 0.99 if gamma is None else gamma, 0.0, 1.0, high_inclusive=False))

    def add(self, obs: dict[str, np.ndarray], next_obs: dict[str, np.ndarray], *args: Any, **kwargs: Any) -> None:
        step = next_obs["achieved_goal"] - obs["achieved_goal"]
        self.held[self.pos] = np.linalg.norm(step, axis=-1) < self.held_step
        super().add(obs, next_obs, *args, **kwargs)

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> DictReplayBufferSamples:  # type: ignore[override]
        if self.n_steps == 1 and self.held_share == 0:
            return super().sample(batch_size, env)
        is_valid = self.ep_length > 0
        if not np.any(is_valid):
            raise RuntimeError("Unable to sample before the end of the first episode")
        held = np.flatnonzero(is_valid & self.held)
        n_held = round(self.held_share * batch_size) if len(held) else 0
        # The global generator, as HerReplayBuffer draws: SB3's set_random_seed seeds it.
        rand = np.random
        sampled = rand.choice(np.flatnonzero(is_valid), size=batch_size - n_held)
        if n_held:
            sampled = rand.permutation(np.concatenate([sampled, rand.choice(held, size=n_held)]))
        batch_indices, env_indices = np.unravel_index(sampled, is_valid.shape)
        # The first her_ratio of the batch is relabelled (HerReplayBuffer's own split).
        n_virtual = int(self.her_ratio * batch_size)
        goals = self.observations["desired_goal"][batch_indices, env_indices].copy()
        goals[:n_virtual] = self._sample_goals(batch_indices[:n_virtual], env_indices[:n_virtual])
        return self.n_step_samples(batch_indices, env_indices, goals, env)

    def n_step_samples(
        self,
        batch_indices: np.ndarray,
        env_indices: np.ndarray,
        goals: np.ndarray,
        env: VecNormalize | None = None,
    ) -> DictReplayBufferSamples:
        """The transitions at ``(batch_indices, env_indices)`` with desired goal ``goals``,
        their ``n_steps``-step returns and the bootstrap state ``m <= n_steps`` steps on (cut
        at the episode's last stored step or its first true termination)."""
        n = self.n_steps
        ep_end = self.ep_start[batch_indices, env_indices] + self.ep_length[batch_indices, env_indices]
        in_episode = (ep_end - batch_indices) % self.buffer_size  # steps left, >= 1
        in_episode[in_episode == 0] = self.buffer_size
        ks = np.arange(n)[None, :]
        idx = (batch_indices[:, None] + ks) % self.buffer_size
        envs = env_indices[:, None]
        terminal = (self.dones[idx, envs] * (1 - self.timeouts[idx, envs])) > 0
        # m: steps summed, up to the episode's end or through its first true termination.
        last = np.minimum(in_episode, n) - 1
        first_terminal = np.where(terminal.any(axis=1), terminal.argmax(axis=1), n - 1)
        last = np.minimum(last, first_terminal)
        mask = ks <= last[:, None]
        achieved = self.next_observations["achieved_goal"][idx, envs]  # (B, n, goal_dim)
        batch, _, goal_dim = achieved.shape
        rewards = self.env.env_method(
            "compute_reward",
            achieved.reshape(batch * n, goal_dim),
            np.repeat(goals, n, axis=0),
            list(copy.deepcopy(self.infos[idx, envs].reshape(-1))) if self.copy_info_dict else [{} for _ in range(batch * n)],
            indices=[0],
        )[0]
        rewards = self._normalize_reward(rewards.astype(np.float32).reshape(batch, n), env)
        returns = (rewards * self.gamma**ks * mask).sum(axis=1, keepdims=True)
        final = idx[np.arange(batch), last]
        obs = {key: o[batch_indices, env_indices] for key, o in self.observations.items()}
        next_obs = {key: o[final, env_indices] for key, o in self.next_observations.items()}
        obs["desired_goal"] = goals
        next_obs["desired_goal"] = goals
        dones = self.dones[final, env_indices] * (1 - self.timeouts[final, env_indices])
        return DictReplayBufferSamples(
            observations={k: self.to_torch(v) for k, v in self._normalize_obs(obs, env).items()},
            actions=self.to_torch(self.actions[batch_indices, env_indices]),
            next_observations={k: self.to_torch(v) for k, v in self._normalize_obs(next_obs, env).items()},
            dones=self.to_torch(dones).reshape(-1, 1),
            rewards=self.to_torch(returns.astype(np.float32)),
            discounts=self.to_torch((self.gamma ** (last + 1)).astype(np.float32).reshape(-1, 1)),
        )


__all__ = ["NStepHerReplayBuffer"]
