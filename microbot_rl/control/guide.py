"""Guided exploration: the sensed recovery rule as a teacher during training, never at deployment.

A robot held behind an RBC is an exploration problem for DDPG: Gaussian action noise about a
policy that heads for the target rarely finds the way round, so the replay buffer holds few
escapes for the critic to value. :class:`SensedGuide` watches every training env; where a robot
stalls, it plans the route the sensed recovery rule would
(:func:`~microbot_rl.control.planning.sensed_route`, on what the robot's sensor can see) and for
a few control steps the algorithm acts for the carrot on it instead of the episode's target
(:class:`~microbot_rl.nav.algorithms.GuidedExploration`). Those transitions are stored with the
episode's own goal, so they are ordinary off-policy data: the critic learns what escaping is
worth, and the actor, trained on the critic only, learns to escape without the rule. The
evaluated and shipped policy is the plain actor (a jump-start by a guide policy: Uchendu et al.,
"Jump-start reinforcement learning", ICML 2023).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from microbot_rl.control.planning import carrot_index, sensed_route
from microbot_rl.errors import check_int, check_range
from microbot_rl.world.scene import Scene


class SensedGuide:
    """Per training env: a robot that came less than ``min_progress`` (a) nearer its target in
    the last ``window`` control steps, and is farther than ``min_progress`` from it, is guided
    (with probability ``share``) along a sensed route for at most ``detour_steps`` control steps,
    towards a carrot ``carrot`` (a) ahead on it; then a full ``window`` passes before the next.
    The defaults are the figures' recovery rule (``conf/figure/recovery/sensed.yaml``).

    :param window: control steps looked back for progress
    :param min_progress: progress (a) below which a robot counts as stalled
    :param detour_steps: control steps a guided detour lasts at most
    :param sensed_range: radius (a) of the free space the route may use (the sensor cube's
        inscribed sphere)
    :param resolution: planning grid voxel (a)
    :param carrot: distance (a) ahead on the route of the target acted for
    :param share: probability that a stall is guided (the rest explore as usual)
    :param seed: seed of the ``share`` draws
    """

    def __init__(
        self,
        window: int = 15,
        min_progress: float = 4.0,
        detour_steps: int = 10,
        sensed_range: float = 13.75,
        resolution: float = 1.0,
        carrot: float = 4.0,
        share: float = 1.0,
        seed: int = 0,
    ) -> None:
        self.window = check_int("guide.window", window, 1)
        self.min_progress = check_range("guide.min_progress", min_progress, 0.0)
        self.detour_steps = check_int("guide.detour_steps", detour_steps, 1)
        self.sensed_range = check_range("guide.sensed_range", sensed_range, 2.0, 50.0)
        self.resolution = check_range("guide.resolution", resolution, 0.25, 5.0)
        self.carrot = check_range("guide.carrot", carrot, 0.5, 50.0)
        self.share = check_range("guide.share", share, 0.0, 1.0)
        self._rng = np.random.default_rng(check_int("guide.seed", seed, 0))
        self._goal = np.zeros((0, 3))
        self.guided_steps = 0  # control steps acted for a carrot, over the whole run
        self.detours = 0

    def _start(self, n: int) -> None:
        self._goal = np.full((n, 3), np.nan)
        self._history = np.zeros((n, self.window + 1))
        self._seen = np.zeros(n, dtype=np.int64)  # steps since the episode began or a detour ended
        self._left = np.zeros(n, dtype=np.int64)
        self._route: list[np.ndarray | None] = [None] * n
        self._index = np.zeros(n, dtype=np.int64)

    def targets(self, position: np.ndarray, goal: np.ndarray, scene_of: Callable[[int], Scene]) -> np.ndarray:
        """This control step's guided targets ``(n_envs, 3)``: the carrot where an env is
        guided, NaN where it acts for its own goal.

        :param position: each env's robot position (a), ``(n_envs, 3)``
        :param goal: each env's episode target (a), ``(n_envs, 3)``; a new one starts a new
            episode's watch
        :param scene_of: the scene env ``i`` is in now (asked only when a route is planned)
        """
        position = np.asarray(position, dtype=np.float64)
        goal = np.asarray(goal, dtype=np.float64)
        if len(self._goal) != len(goal):
            self._start(len(goal))
        fresh = np.any(goal != self._goal, axis=1)
        self._goal[fresh] = goal[fresh]
        self._seen[fresh] = 0
        self._left[fresh] = 0
        distance = np.linalg.norm(goal - position, axis=1)
        self._history = np.roll(self._history, -1, axis=1)
        self._history[:, -1] = distance
        self._seen += 1
        watched = (self._seen > self.window) & (self._left == 0)
        stalled = watched & (self._history[:, 0] - distance < self.min_progress) & (distance > self.min_progress)
        for b in np.flatnonzero(stalled):
            self._seen[b] = 0
            if self._rng.random() >= self.share:
                continue
            route = sensed_route(scene_of(int(b)), position[b], goal[b], self.sensed_range, self.resolution, self.min_progress)
            if route is not None:
                self._route[b], self._index[b], self._left[b] = route, 0, self.detour_steps
                self.detours += 1
        out = np.full_like(goal, np.nan)
        for b in np.flatnonzero(self._left > 0):
            route = self._route[b]
            i = self._index[b] = carrot_index(route, self._index[b], position[b], self.carrot)
            if i == len(route) - 1 and np.linalg.norm(route[i] - position[b]) < 0.5 * self.carrot:
                self._left[b] = 0  # at the route's end: the robot acts for its goal again
                self._seen[b] = 0
                continue
            out[b] = route[i]
            self._left[b] -= 1
            if self._left[b] == 0:
                self._seen[b] = 0
        self.guided_steps += int(np.isfinite(out[:, 0]).sum())
        return out


__all__ = ["SensedGuide"]
