"""The robot's local 3D sensor: a binary voxel cube aligned with its frame.

Voxel ``[i, j, k]`` has its centre at ``r + w ((i - c) p + (j - c) q1 + (k - c) q2)`` with
``c = (n - 1) / 2``, ``w`` the voxel width and ``(p, q1, q2)`` the robot's frame
(:func:`microbot_rl.world.robot.steering_frame`): axis 0 looks ahead, axis 1 along ``q1``, axis 2
along ``q2``. A voxel reads 1 when its centre is inside a padded RBC or outside the padded wall,
the same exact test the collision rule uses (no pre-rasterisation, so no disagreement bound).

Two presets (both plain configs): the authors' code and supplement, 11^3 voxels of 2.5 a
(range 27.5 a = 13.75 µm); the paper's text, 30^3 voxels of 1 a (range 30 a = 15 µm).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from microbot_rl.errors import check_int, check_range
from microbot_rl.world.robot import frames, steering_frame
from microbot_rl.world.scene import SceneArrays, blocked_points


@njit(cache=True, parallel=True)
def _sense(sa: SceneArrays, pos, ori, n, width, out):
    half = 0.5 * (n - 1)
    n3 = n * n * n
    flat = out.reshape(pos.shape[0], n3)
    for b in prange(pos.shape[0]):
        pts = np.empty((n3, 3))
        px, py, pz = ori[b, 0], ori[b, 1], ori[b, 2]
        q1x, q1y, q1z, q2x, q2y, q2z = steering_frame(px, py, pz)
        v = 0
        for i in range(n):
            a = (i - half) * width
            ax = pos[b, 0] + a * px
            ay = pos[b, 1] + a * py
            az = pos[b, 2] + a * pz
            for j in range(n):
                bj = (j - half) * width
                bx = ax + bj * q1x
                by = ay + bj * q1y
                bz = az + bj * q1z
                for k in range(n):
                    ck = (k - half) * width
                    pts[v, 0] = bx + ck * q2x
                    pts[v, 1] = by + ck * q2y
                    pts[v, 2] = bz + ck * q2z
                    v += 1
        blocked_points(sa, pts, flat[b])


class VoxelSensor:
    """Binary voxel cube of ``size^3`` voxels of edge ``voxel_width`` (a).

    :param size: voxels per edge (the paper's text: 30; the authors' code: 11)
    :param voxel_width: voxel edge in a (30 -> 1 a; 11 -> 2.5 a)
    """

    def __init__(self, size: int = 11, voxel_width: float = 2.5) -> None:
        self.size = check_int("sensor.size", size, 1, 64)
        self.voxel_width = check_range("sensor.voxel_width", voxel_width, 0.0, 10.0, low_inclusive=False)

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.size, self.size, self.size)

    @property
    def range(self) -> float:
        """Edge of the sensed cube, ``size * voxel_width`` (a)."""
        return self.size * self.voxel_width

    def sense(self, arrays: SceneArrays, pos: np.ndarray, ori: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Voxel cubes of a batch: ``uint8`` array ``(N, size, size, size)`` of 0/1.

        ``ori`` need not be normalised.
        """
        pos = np.ascontiguousarray(pos, dtype=np.float64).reshape(-1, 3)
        ori = np.asarray(ori, dtype=np.float64).reshape(-1, 3)
        ori = np.ascontiguousarray(ori / np.linalg.norm(ori, axis=1, keepdims=True))
        if out is None:
            out = np.empty((pos.shape[0], *self.shape), dtype=np.uint8)
        _sense(arrays, pos, ori, self.size, self.voxel_width, out.view(np.bool_))
        return out

    def voxel_centres(self, pos: np.ndarray, ori: np.ndarray) -> np.ndarray:
        """Lab-frame voxel centres, ``(N, size, size, size, 3)``, for plots and reference checks."""
        pos = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
        ori = np.asarray(ori, dtype=np.float64).reshape(-1, 3)
        ori = np.ascontiguousarray(ori / np.linalg.norm(ori, axis=1, keepdims=True))
        q1, q2 = frames(ori)
        off = (np.arange(self.size) - 0.5 * (self.size - 1)) * self.voxel_width
        i, j, k = np.meshgrid(off, off, off, indexing="ij")
        return (
            pos[:, None, None, None, :]
            + i[None, ..., None] * ori[:, None, None, None, :]
            + j[None, ..., None] * q1[:, None, None, None, :]
            + k[None, ..., None] * q2[:, None, None, None, :]
        )
