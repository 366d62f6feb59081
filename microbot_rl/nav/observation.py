"""What the policy sees, built the same way by the env and by batched evaluation.

Keys of the dict observation (all lab frame, float32 unless noted):

- ``observation``: orientation ``p`` (3,);
- ``voxels``: the voxel cube, bit-packed to ``ceil(n^3 / 8)`` uint8 (a 1-D vector, so SB3 never
  mistakes it for an image and divides by 255);
- ``achieved_goal``: robot position (a), (3,);
- ``desired_goal``: target position (a), (3,).

The target in the robot frame is *not* stored: HER relabels ``desired_goal`` only, so the
features extractor computes it from ``achieved_goal``, ``desired_goal`` and ``p``.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from microbot_rl.world.voxel_sensor import VoxelSensor


def observation_space(sensor: VoxelSensor, bound: float = 1e4) -> spaces.Dict:
    n_bytes = (sensor.size**3 + 7) // 8
    goal = spaces.Box(-bound, bound, (3,), np.float32)
    return spaces.Dict(
        {
            "observation": spaces.Box(-1.0, 1.0, (3,), np.float32),
            "voxels": spaces.Box(0, 255, (n_bytes,), np.uint8),
            "achieved_goal": goal,
            "desired_goal": goal,
        }
    )


def pack_voxels(voxels: np.ndarray) -> np.ndarray:
    """``(N, n, n, n)`` 0/1 -> ``(N, ceil(n^3 / 8))`` uint8 (little bit order)."""
    return np.packbits(voxels.reshape(len(voxels), -1), axis=1, bitorder="little")


def unpack_voxels(packed: np.ndarray, size: int) -> np.ndarray:
    """Inverse of :func:`pack_voxels`."""
    flat = np.unpackbits(packed, axis=1, count=size**3, bitorder="little")
    return flat.reshape(len(packed), size, size, size)


def build_observation(pos: np.ndarray, ori: np.ndarray, voxels: np.ndarray, targets: np.ndarray) -> dict[str, np.ndarray]:
    """Batched observation dict from simulator state, sensed voxels and targets."""
    return {
        "observation": ori.astype(np.float32),
        "voxels": pack_voxels(voxels),
        "achieved_goal": pos.astype(np.float32),
        "desired_goal": np.asarray(targets, dtype=np.float32),
    }
