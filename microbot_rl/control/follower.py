"""The high-level controller (paper Algorithm 1): targets fed along a path.

A path is sampled densely at equal arc length once, and each robot keeps an index into the
samples. Every control step the index advances (never back) to the first sample at least
``d_s`` from the robot, or the path's end: that sample is the robot's low-level target.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from microbot_rl.errors import check_range
from microbot_rl.world.paths import Path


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
    against the wall): if its target advanced less than ``min_progress`` (a, along the path) in
    the last ``window`` control steps, it is sent for ``detour_steps`` steps to a random free
    point ``detour_distance`` away, then Algorithm 1 resumes.
    """

    window: int = 30
    min_progress: float = 4.0
    detour_distance: float = 10.0
    detour_steps: int = 10
    seed: int = 0


class PathFollower:
    """Algorithm 1 for a batch of robots on one path.

    :param path: the path to follow
    :param d_s: look-ahead distance (a); paper 20, authors' code 13-30
    :param n_robots: batch size
    :param spacing: arc-length resolution of the path samples (a)
    :param recovery: optional :class:`Recovery` for robots that stop progressing
    :param scene: the scene detour targets must be free in (with ``recovery``)
    """

    def __init__(self, path: Path, d_s: float = 20.0, n_robots: int = 1, spacing: float = 0.25,
                 recovery: Recovery | None = None, scene=None) -> None:  # fmt: skip
        self.path = path
        self.d_s = check_range("params.d_s", d_s, 0.0, low_inclusive=False)
        self.samples = np.ascontiguousarray(path.sample(spacing))
        self.spacing = spacing
        self.index = np.zeros(n_robots, dtype=np.int64)
        self.recovery = recovery
        self.scene = scene
        if recovery is not None:
            self._rng = np.random.default_rng(recovery.seed)
            self._history: list[np.ndarray] = []
            self._age = np.zeros(n_robots, dtype=np.int64)  # steps since the last detour ended
            self._detour = np.zeros((n_robots, 3))
            self._detour_left = np.zeros(n_robots, dtype=np.int64)
            self.detours = 0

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
        self._history.append(self.index.copy())
        if len(self._history) > r.window + 1:
            self._history.pop(0)
        self._age += 1
        if len(self._history) == r.window + 1:
            advanced = (self.index - self._history[0]) * self.spacing
            stuck = (advanced < r.min_progress) & (self._age > r.window)
            stuck &= self.index < self.finished_index
            for b in np.flatnonzero(stuck):
                self._detour[b] = self._free_point_near(pos[b], r.detour_distance)
                self._detour_left[b] = r.detour_steps
                self._age[b] = -r.detour_steps  # a full window after the detour before the next
                self.detours += 1
        active = self._detour_left > 0
        self._detour_left[active] -= 1
        return np.where(active[:, None], self._detour, targets)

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
        return (self.index == self.finished_index) & (
            np.linalg.norm(np.asarray(pos) - end, axis=1) < tolerance
        )
