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

from microbot_rl.errors import ConfigError, check_range
from microbot_rl.world.network import VesselNetwork
from microbot_rl.world.paths import point_ahead, random_path_through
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
    :param path_fraction: share of episodes whose target is set as Algorithm 1 sets it: on a
        random path through the start (:func:`~microbot_rl.world.paths.random_path_through`:
        along the vessel's axis, straight, centreline or helical), the first point at least
        ``d_s`` ahead, ``d_s`` uniform in ``lookahead`` (capped by the curriculum). The target
        stays fixed for the episode, so HER's relabelled goals stay consistent.
    :param lookahead: ``(low, high)`` range of ``d_s`` (a) for the path targets
    :param blocked_fraction: share of episodes whose (uniformly drawn) target lies behind an
        obstacle: the straight segment from the start to it passes through an RBC (in a
        straight vessel; in a curved one also the bend of the wall), so the robot must go
        round. These are the episodes in which a policy is held behind RBCs.

    In a vessel network every target is a path target (along the lumen, through its junctions):
    a uniform one could lie in a neighbouring branch, across the wall.
    """

    def __init__(
        self,
        arrival_threshold: float = 3.0,
        min_distance: float = 0.0,
        max_distance: float = 30.0,
        curriculum_fraction: float = 1.0,
        path_fraction: float = 0.0,
        lookahead: tuple[float, float] = (13.0, 30.0),
        blocked_fraction: float = 0.0,
    ) -> None:
        self.arrival_threshold = check_range("env.task.arrival_threshold", arrival_threshold, 0.0, low_inclusive=False)
        self.min_distance = check_range("env.task.min_distance", min_distance, 0.0)
        self.max_distance = check_range("env.task.max_distance", max_distance, self.min_distance, low_inclusive=False)
        self.path_fraction = check_range("env.task.path_fraction", path_fraction, 0.0, 1.0)
        if len(lookahead) != 2:
            raise ConfigError("env.task.lookahead", list(lookahead), "[low, high], 0 < low <= high")
        lo, hi = (float(x) for x in lookahead)
        if not 0.0 < lo <= hi:
            raise ConfigError("env.task.lookahead", list(lookahead), "[low, high], 0 < low <= high")
        self.lookahead = (lo, hi)
        self.blocked_fraction = check_range("env.task.blocked_fraction", blocked_fraction, 0.0, 1.0)
        if self.path_fraction + self.blocked_fraction > 1.0:
            raise ConfigError(
                "env.task.blocked_fraction",
                blocked_fraction,
                f"[0, 1 - env.task.path_fraction] = [0, {1.0 - self.path_fraction:g}]",
            )
        self.curriculum_fraction = 1.0
        self.set_curriculum(curriculum_fraction)

    def set_curriculum(self, fraction: float) -> None:
        """Curriculum hook: draw distances up to ``fraction * max_distance`` from now on."""
        self.curriculum_fraction = check_range("ReachTarget.set_curriculum: fraction", fraction, 0.0, 1.0, argument=True)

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

    def sample_target(self, rng: np.random.Generator, scene: Scene, start: np.ndarray, tries: int = 1000) -> np.ndarray:
        """A free point whose inf-norm distance from ``start`` is uniform in
        ``[min_distance, distance_cap]`` (direction uniform over the cube's surface), or, in a
        share ``path_fraction`` of the calls, a path target, and in a share
        ``blocked_fraction`` a target behind an RBC, and in a network always a path target (see
        the class docstring; drawn uniformly as above if 20 (network: 50) tries give none)."""
        if isinstance(scene.vessel, VesselNetwork):
            target = self._path_target(rng, scene, start, tries=50)
            if target is not None:
                return target
            return self._uniform_target(rng, scene, start, tries)
        special = self.path_fraction + self.blocked_fraction
        if special > 0.0:
            u = rng.random()
            if u < self.path_fraction:
                target = self._path_target(rng, scene, start)
            elif u < special:
                target = self._blocked_target(rng, scene, start)
            else:
                target = None
            if target is not None:
                return target
        return self._uniform_target(rng, scene, start, tries)

    def _uniform_target(self, rng: np.random.Generator, scene: Scene, start: np.ndarray, tries: int = 1000) -> np.ndarray:
        for _ in range(tries):
            d = rng.uniform(self.min_distance, self.distance_cap)
            offset = rng.uniform(-d, d, 3)
            offset[rng.integers(3)] = d * rng.choice((-1.0, 1.0))
            target = start + offset
            if not scene.blocked(target[None])[0]:
                return target
        raise RuntimeError(f"no free target within {self.distance_cap} a of {start.tolist()} after {tries} tries")

    def _path_target(self, rng: np.random.Generator, scene: Scene, start: np.ndarray, tries: int = 20) -> np.ndarray | None:
        lo, hi = self.lookahead
        hi = max(min(hi, self.distance_cap), self.min_distance)
        for _ in range(tries):
            path = random_path_through(scene.vessel, start, rng, length=2.0 * self.lookahead[1])
            target = point_ahead(path.points, start, rng.uniform(min(lo, hi), hi))
            if self.distance(start, target) >= self.min_distance and not scene.blocked(target[None])[0]:
                return target
        return None

    def _blocked_target(self, rng: np.random.Generator, scene: Scene, start: np.ndarray, tries: int = 20) -> np.ndarray | None:
        for _ in range(tries):
            target = self._uniform_target(rng, scene, start)
            if segment_blocked(scene, start, target):
                return target
        return None


def segment_blocked(scene: Scene, a: np.ndarray, b: np.ndarray, step: float = 0.5) -> bool:
    """Whether the straight segment from ``a`` to ``b`` passes through an RBC (or the wall),
    tested every ``step`` (a) for the robot's centre."""
    n = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
    return bool(scene.blocked(a + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a)).any())
