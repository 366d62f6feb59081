"""Paths for the high-level controller: parametric curves ``T(q)`` sampled at equal arc length."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from microbot_rl.errors import check_range
from microbot_rl.world.vessel import CurvedVessel


class Path(ABC):
    """A parametric curve ``T(q)``, ``q`` in ``[0, q_end]`` (lengths in a)."""

    q_end: float

    @abstractmethod
    def point(self, q: np.ndarray) -> np.ndarray:
        """``T(q)``, shape ``(..., 3)``."""

    def sample(self, spacing: float = 0.25, oversample: int = 64) -> np.ndarray:
        """Points along the path at (nearly) equal arc-length ``spacing`` (a)."""
        check_range("path.spacing", spacing, 0.0, low_inclusive=False)
        q = np.linspace(0.0, self.q_end, 4096 * oversample)
        pts = self.point(q)
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        targets = np.arange(0.0, s[-1], spacing)
        qs = np.interp(np.append(targets, s[-1]), s, q)
        return self.point(qs)

    def length(self) -> float:
        pts = self.sample(0.05)
        return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


class StraightPath(Path):
    """Segment from ``start`` to ``end`` (e.g. the vessel axis, bottom to top)."""

    def __init__(self, start, end) -> None:
        self.start = np.asarray(start, dtype=np.float64)
        self.end = np.asarray(end, dtype=np.float64)
        self.q_end = 1.0

    def point(self, q):
        q = np.asarray(q, dtype=np.float64)[..., None]
        return self.start + q * (self.end - self.start)


class CenterlinePath(Path):
    """The axis of a :class:`~microbot_rl.world.vessel.CurvedVessel`, ``z_start`` to ``z_end``."""

    def __init__(self, vessel: CurvedVessel, z_start: float = 1.0, z_end: float | None = None):
        self.vessel = vessel
        self.z_start = z_start
        self.q_end = (vessel.length if z_end is None else z_end) - z_start

    def point(self, q):
        return self.vessel.centreline(self.z_start + np.asarray(q, dtype=np.float64))


class PatrolPath(Path):
    """Paper Eq. 2: ``x = R0 cos(k2 q) cos(k3 q)``, ``y = R0 cos(k2 q) sin(k3 q)``, ``z = k1 q``.

    Defaults are the paper's (``k1 = 5``, ``k2 = 5``, ``k3 = 7``, ``R0 = 45``), for the R = 50
    vessel; ``z_end`` (a) sets ``q_end = z_end / k1``.
    """

    def __init__(self, z_end: float, r0: float = 45.0, k1: float = 5.0, k2: float = 5.0,
                 k3: float = 7.0, z_start: float = 0.0) -> None:  # fmt: skip
        self.r0, self.k1, self.k2, self.k3 = r0, k1, k2, k3
        self.z_start = z_start
        self.q_end = check_range("path.z_end", z_end, z_start, low_inclusive=False) / k1

    def point(self, q):
        q = np.asarray(q, dtype=np.float64)
        r = self.r0 * np.cos(self.k2 * q)
        return np.stack([r * np.cos(self.k3 * q), r * np.sin(self.k3 * q),
                         self.z_start + self.k1 * q], axis=-1)  # fmt: skip


class PolylinePath(Path):
    """A path through ``points`` (e.g. a planned route), parametrised by arc length ``q``."""

    def __init__(self, points) -> None:
        pts = np.asarray(points, dtype=np.float64)
        keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-12])
        self.points = pts[keep]
        seg = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        self.s = np.concatenate([[0.0], np.cumsum(seg)])
        self.q_end = float(self.s[-1])

    def point(self, q):
        q = np.asarray(q, dtype=np.float64)
        if len(self.points) == 1:
            return np.broadcast_to(self.points[0], (*q.shape, 3)).copy()
        return np.stack([np.interp(q, self.s, self.points[:, d]) for d in range(3)], axis=-1)
