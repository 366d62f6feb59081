"""Batched evaluation of a low-level policy: many robots in lockstep, one policy call a step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from stable_baselines3.common.policies import BasePolicy

from microbot_rl.controllers import Controller, LearnedController
from microbot_rl.nav.policy import LoadedPolicy
from microbot_rl.rbc import random_axes
from microbot_rl.robot import RobotParams
from microbot_rl.rollout import rollout
from microbot_rl.scene import Scene
from microbot_rl.voxel_sensor import VoxelSensor


@dataclass(frozen=True)
class LowLevelResult:
    n_episodes: int
    success_fraction: float
    mean_steps: float  # control steps to first arrival, over successful episodes
    mean_optimal_steps: float  # straight-line distance / (v_sp t_c), over the same episodes


def sample_starts_targets(
    scene: Scene,
    n: int,
    distance: tuple[float, float],
    rng: np.random.Generator,
    margin: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Free starts and free targets at a Euclidean distance uniform in ``distance`` (a)."""
    starts, targets = [], []
    while len(starts) < n:
        s = scene.vessel.sample_inside(rng, 4 * n, margin)
        s = s[~scene.blocked(s)]
        d = rng.uniform(*distance, size=len(s))
        t = s + random_axes(rng, len(s)) * d[:, None]
        ok = ~scene.blocked(t) & ~scene.vessel.outside(t, margin, margin)
        starts.extend(s[ok])
        targets.extend(t[ok])
    return np.array(starts[:n]), np.array(targets[:n])


def first_arrival(traj: np.ndarray, targets: np.ndarray, threshold: float) -> np.ndarray:
    """Control step of first arrival (inf-norm ``< threshold``) per robot, ``-1`` if never.

    :param traj: ``(T + 1, N, 3)`` positions from :func:`~microbot_rl.rollout.rollout`
    """
    arrived = np.max(np.abs(traj[1:] - targets[None]), axis=2) < threshold
    return np.where(arrived.any(axis=0), arrived.argmax(axis=0) + 1, -1)


def evaluate_lowlevel(
    policy: Controller | LoadedPolicy | BasePolicy,
    scene: Scene,
    sensor: VoxelSensor,
    physics: RobotParams,
    n_episodes: int = 200,
    distance: tuple[float, float] = (10.0, 40.0),
    max_steps: int = 200,
    arrival_threshold: float = 2.0,
    seed: int = 0,
) -> LowLevelResult:
    """Success fraction and steps to arrival against the straight-line optimum, for a trained
    policy (anything with SB3's ``predict``) or any :class:`~microbot_rl.controllers.Controller`."""
    rng = np.random.default_rng(seed)
    starts, targets = sample_starts_targets(scene, n_episodes, distance, rng)
    controller = policy if hasattr(policy, "act") else LearnedController(policy)
    traj = rollout(
        controller, scene, starts, random_axes(rng, n_episodes), physics, sensor,
        lambda pos: targets, max_steps, seed=seed,
    )  # fmt: skip
    arrival = first_arrival(traj, targets, arrival_threshold)
    ok = arrival > 0
    optimal = np.linalg.norm(targets - starts, axis=1) / physics.step_length
    return LowLevelResult(
        n_episodes=n_episodes,
        success_fraction=float(ok.mean()),
        mean_steps=float(arrival[ok].mean()) if ok.any() else float("nan"),
        mean_optimal_steps=float(optimal[ok].mean()) if ok.any() else float("nan"),
    )
