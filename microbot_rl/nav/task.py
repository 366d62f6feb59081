"""The low-level task: reach a target point. Vectorised over batches, from the goals alone.

Reward and termination are chosen so that HER's relabelled samples are consistent: SB3's
``HerReplayBuffer`` keeps the stored ``done`` of a transition when it swaps its goal, so a
goal-dependent termination would be wrong for every relabelled goal. Here the reward is
``-1`` per control step until the robot is within ``arrival_threshold`` (inf-norm) of the
target, ``0`` while it is there, and an episode never terminates on success; it is only
truncated by the time limit (which SB3 does not bootstrap through). ``Q`` then counts the
discounted steps to arrival, and a robot that arrives learns to stay (hover) there.
"""

from __future__ import annotations

import numpy as np

from microbot_rl.errors import check_range
from microbot_rl.world.scene import Scene


class ReachTarget:
    """Reach a point target.

    :param arrival_threshold: inf-norm distance (a) that counts as arrived: 3 a in training,
        2 a in tests (authors' ``finishThresh``)
    :param min_distance: smallest start-target inf-norm distance drawn (a)
    :param max_distance: ``S_m``, the largest start-target inf-norm distance (a) once the
        curriculum is complete
    :param curriculum_fraction: the current cap as a fraction of ``max_distance`` (the
        curriculum's ``T_e + (T_s - T_e) exp(-k / T_d)``), 1 without a curriculum
    """

    def __init__(
        self,
        arrival_threshold: float = 3.0,
        min_distance: float = 0.0,
        max_distance: float = 30.0,
        curriculum_fraction: float = 1.0,
    ) -> None:
        self.arrival_threshold = check_range(
            "env.task.arrival_threshold", arrival_threshold, 0.0, low_inclusive=False
        )
        self.min_distance = check_range("env.task.min_distance", min_distance, 0.0)
        self.max_distance = check_range(
            "env.task.max_distance", max_distance, self.min_distance, low_inclusive=False
        )
        self.curriculum_fraction = 1.0
        self.set_curriculum(curriculum_fraction)

    def set_curriculum(self, fraction: float) -> None:
        """Curriculum hook: draw distances up to ``fraction * max_distance`` from now on."""
        self.curriculum_fraction = check_range(
            "ReachTarget.set_curriculum: fraction", fraction, 0.0, 1.0, argument=True
        )

    @property
    def distance_cap(self) -> float:
        return max(self.curriculum_fraction * self.max_distance, self.min_distance)

    def distance(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        """Inf-norm distance between goals, batched over leading axes."""
        return np.max(np.abs(np.asarray(achieved) - np.asarray(desired)), axis=-1)

    def is_success(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        return self.distance(achieved, desired) < self.arrival_threshold

    def compute_reward(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        """``0`` if arrived, else ``-1``; float32, any batch shape."""
        return -(~self.is_success(achieved, desired)).astype(np.float32)

    def sample_target(
        self, rng: np.random.Generator, scene: Scene, start: np.ndarray, tries: int = 1000
    ) -> np.ndarray:
        """A free point whose inf-norm distance from ``start`` is uniform in
        ``[min_distance, distance_cap]`` (direction uniform over the cube's surface)."""
        for _ in range(tries):
            d = rng.uniform(self.min_distance, self.distance_cap)
            offset = rng.uniform(-d, d, 3)
            offset[rng.integers(3)] = d * rng.choice((-1.0, 1.0))
            target = start + offset
            if not scene.blocked(target[None])[0]:
                return target
        raise RuntimeError(
            f"no free target within {self.distance_cap} a of {start.tolist()} after {tries} tries"
        )
