"""The high-level controller (paper Algorithm 1): targets fed along a path.

A path is sampled densely at equal arc length once, and each robot keeps an index into the
samples. Every control step the index advances (never back) to the first sample at least
``d_s`` from the robot, or the path's end: that sample is the robot's low-level target.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from microbot_rl.control.planning import carrot_index, sensed_route
from microbot_rl.errors import ConfigError, check_int, check_range
from microbot_rl.world.paths import Path

RECOVERY_MODES = ("random", "sensed")


@njit(cache=True)
def _advance(samples, index, pos, d_s):
    for b in range(pos.shape[0]):
        i = index[b]
        last = samples.shape[0] - 1
        while i < last:
            dx = samples[i, 0] - pos[b, 0]
            dy = samples[i, 1] - pos[b, 1]
            dz = samples[i, 2] - pos[b, 2]
            if dx * dx + dy * dy + dz * dz >= d_s * d_s:
                break
            i += 1
        index[b] = i


@dataclass(frozen=True)
class Recovery:
    """A rule on top of Algorithm 1 for a robot that stopped progressing (trapped behind RBCs
    against the wall): if it progressed less than ``min_progress`` (a) in the last ``window``
    control steps (its target's advance along the path; once the target is the path's end, its
    approach to it, until it is within ``min_progress``), it is sent on a detour of at most
    ``detour_steps`` control steps, then Algorithm 1 resumes.

    ``mode="random"``: the detour target is a random free point ``detour_distance`` away.
    ``mode="sensed"``: a route is planned on what the robot can sense, the free space within
    ``sensed_range`` (a; 13.75 a is the inscribed sphere of the 11^3 x 2.5 a sensor cube,
    seen at any heading) at ``resolution`` (a), to the reachable point nearest its Algorithm 1
    target; the detour target runs ``carrot`` (a) ahead along it. Where nothing reachable is
    ``min_progress`` nearer the target than the robot, the random detour is taken instead.
    The defaults are the rule chosen on validation maps (``make recovery``).
    """

    window: int = 15
    min_progress: float = 4.0
    detour_distance: float = 10.0
    detour_steps: int = 10
    seed: int = 0
    mode: str = "sensed"
    sensed_range: float = 13.75
    resolution: float = 1.0
    carrot: float = 4.0

    def __post_init__(self) -> None:
        check_int("params.recovery.window", self.window, 1)
        check_range("params.recovery.min_progress", self.min_progress, 0.0)
        check_range("params.recovery.detour_distance", self.detour_distance, 0.0, 100.0)
        check_int("params.recovery.detour_steps", self.detour_steps, 1)
        if self.mode not in RECOVERY_MODES:
            raise ConfigError("params.recovery.mode", self.mode, f"one of {list(RECOVERY_MODES)}")
        check_range("params.recovery.sensed_range", self.sensed_range, 2.0, 50.0)
        check_range("params.recovery.resolution", self.resolution, 0.25, 5.0)
        check_range("params.recovery.carrot", self.carrot, 0.5, 50.0)


class PathFollower:
    """Algorithm 1 for a batch of robots on one path.

    :param path: the path to follow
    :param d_s: look-ahead distance (a); paper 20, authors' code 13-30
    :param n_robots: batch size
    :param spacing: arc-length resolution of the path samples (a)
    :param recovery: optional :class:`Recovery` for robots that stop progressing
    :param scene: the scene detour targets must be free in (with ``recovery``)
    """

    def __init__(
        self,
        path: Path,
        d_s: float = 20.0,
        n_robots: int = 1,
        spacing: float = 0.25,
        recovery: Recovery | None = None,
        scene=None,
    ) -> None:
        self.path = path
        self.d_s = check_range("params.d_s", d_s, 0.0, low_inclusive=False)
        self.samples = np.ascontiguousarray(path.sample(spacing))
        self.spacing = spacing
        self.index = np.zeros(n_robots, dtype=np.int64)
        self.recovery = recovery
        self.scene = scene
        if recovery is not None:
            self._rng = np.random.default_rng(recovery.seed)
            self._history: list[np.ndarray] = []  # progress (a) per robot, last window
            self._age = np.zeros(n_robots, dtype=np.int64)  # steps since the last detour ended
            self._detour = np.zeros((n_robots, 3))
            self._detour_left = np.zeros(n_robots, dtype=np.int64)
            self._route: list[np.ndarray | None] = [None] * n_robots
            self._route_index = np.zeros(n_robots, dtype=np.int64)
            self.detours = 0
            self.planned_detours = 0
            if recovery.mode == "sensed" and scene is None:
                raise ValueError("a sensed recovery needs the scene the robot senses")

    @property
    def finished_index(self) -> int:
        return len(self.samples) - 1

    def targets(self, pos: np.ndarray) -> np.ndarray:
        """Advance every robot's target monotonically and return the targets ``(N, 3)``."""
        _advance(self.samples, self.index, np.ascontiguousarray(pos, dtype=np.float64), self.d_s)
        targets = self.samples[self.index]
        if self.recovery is None:
            return targets
        return self._recover(np.asarray(pos, dtype=np.float64), targets)

    def _recover(self, pos: np.ndarray, targets: np.ndarray) -> np.ndarray:
        r = self.recovery
        # Progress: the target's arc length, less the robot's distance to it (constant while
        # the target runs d_s ahead; the approach once the target is the path's end).
        to_target = np.linalg.norm(pos - targets, axis=1)
        self._history.append(self.index * self.spacing - to_target)
        if len(self._history) > r.window + 1:
            self._history.pop(0)
        self._age += 1
        if len(self._history) == r.window + 1:
            advanced = self._history[-1] - self._history[0]
            stuck = (advanced < r.min_progress) & (self._age > r.window)
            stuck &= (self.index < self.finished_index) | (to_target > r.min_progress)
            for b in np.flatnonzero(stuck):
                route = self._sensed_route(pos[b], targets[b]) if r.mode == "sensed" else None
                self._route[b] = route
                self._route_index[b] = 0
                if route is None:
                    self._detour[b] = self._free_point_near(pos[b], r.detour_distance)
                else:
                    self.planned_detours += 1
                self._detour_left[b] = r.detour_steps
                self._age[b] = -r.detour_steps  # a full window after the detour before the next
                self.detours += 1
        for b in np.flatnonzero(self._detour_left > 0):
            route = self._route[b]
            if route is None:
                continue
            i = self._route_index[b] = carrot_index(route, self._route_index[b], pos[b], r.carrot)
            if i == len(route) - 1 and np.linalg.norm(route[i] - pos[b]) < 0.5 * r.carrot:
                self._detour_left[b] = 0  # at the route's end: Algorithm 1 resumes
            self._detour[b] = route[i]
        active = self._detour_left > 0
        self._detour_left[active] -= 1
        return np.where(active[:, None], self._detour, targets)

    def _sensed_route(self, p: np.ndarray, target: np.ndarray) -> np.ndarray | None:
        r = self.recovery
        return sensed_route(self.scene, p, target, r.sensed_range, r.resolution, r.min_progress)

    def _free_point_near(self, p: np.ndarray, distance: float) -> np.ndarray:
        for _ in range(64):
            d = self._rng.normal(size=3)
            q = p + distance * d / np.linalg.norm(d)
            if self.scene is None or not self.scene.blocked(q[None])[0]:
                return q
        return p

    def at_end(self, pos: np.ndarray, tolerance: float = 3.0) -> np.ndarray:
        """Per robot: its target is the path's end and it is within ``tolerance`` (a) of it."""
        end = self.samples[-1]
        return (self.index == self.finished_index) & (np.linalg.norm(np.asarray(pos) - end, axis=1) < tolerance)
