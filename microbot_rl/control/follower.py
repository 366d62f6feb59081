"""The high-level controller (paper Algorithm 1): targets fed along a path.

A path is sampled densely at equal arc length once, and each robot keeps an index into the
samples. Every control step the index advances (never back) to the first sample at least
``d_s`` from the robot, or the path's end: that sample is the robot's low-level target.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from microbot_rl.control.paths import Path
from microbot_rl.errors import check_range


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


class PathFollower:
    """Algorithm 1 for a batch of robots on one path.

    :param path: the path to follow
    :param d_s: look-ahead distance (a); paper 20, authors' code 13-30
    :param n_robots: batch size
    :param spacing: arc-length resolution of the path samples (a)
    """

    def __init__(self, path: Path, d_s: float = 20.0, n_robots: int = 1, spacing: float = 0.25):
        self.path = path
        self.d_s = check_range("controller.d_s", d_s, 0.0, low_inclusive=False)
        self.samples = np.ascontiguousarray(path.sample(spacing))
        self.index = np.zeros(n_robots, dtype=np.int64)

    @property
    def finished_index(self) -> int:
        return len(self.samples) - 1

    def targets(self, pos: np.ndarray) -> np.ndarray:
        """Advance every robot's target monotonically and return the targets ``(N, 3)``."""
        _advance(self.samples, self.index, np.ascontiguousarray(pos, dtype=np.float64), self.d_s)
        return self.samples[self.index]

    def at_end(self, pos: np.ndarray, tolerance: float = 3.0) -> np.ndarray:
        """Per robot: its target is the path's end and it is within ``tolerance`` (a) of it."""
        end = self.samples[-1]
        return (self.index == self.finished_index) & (
            np.linalg.norm(np.asarray(pos) - end, axis=1) < tolerance
        )
