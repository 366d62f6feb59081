"""What the policy sees, built the same way by the env and by batched evaluation.

Keys of the dict observation (all lab frame, float32 unless noted):

- ``observation``: orientation ``p`` (3,);
- ``voxels``: the voxel cube, bit-packed to ``ceil(n^3 / 8)`` uint8 (a 1-D vector, so SB3 never
  mistakes it for an image and divides by 255);
- ``achieved_goal``: robot position (a), (3,);
- ``desired_goal``: target position (a), (3,);
- ``history`` (only with ``env.history = k > 0``): the robot's last ``k`` control steps, most
  recent first, each its displacement in units of a free step ``v_sp t_c`` and the action
  ``u1, u2`` that made it; displacements in the *current* steering frame ``(p, q1, q2)`` (so a
  robot pressed against an RBC reads the same whatever its heading), ``(5 k,)``; zeros before
  the episode's first steps. It depends on the robot's motion only, never on the goal, so HER's
  relabelling of ``desired_goal`` leaves it correct.
- ``critic_voxels`` (only with ``env.critic_sensor``, an asymmetric critic): a second, larger
  cube about the robot, bit-packed like ``voxels``, read by the critic alone (privileged
  information during training; the actor never reads it, so a deployed policy is given none).
  It depends on the robot's state only, never on the goal, so HER's relabelling leaves it
  correct.

The target in the robot frame is *not* stored: HER relabels ``desired_goal`` only, so the
features extractor computes it from ``achieved_goal``, ``desired_goal`` and ``p``.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from microbot_rl.errors import check_int
from microbot_rl.world.robot import frames
from microbot_rl.world.voxel_sensor import VoxelSensor

#: Numbers per remembered control step: a displacement (3) and an action (2).
HISTORY_STEP = 5
#: A remembered displacement is clipped to this many free steps (a Brownian kick can exceed one).
HISTORY_CLIP = 4.0


def packed_size(sensor: VoxelSensor) -> int:
    """Bytes of one bit-packed cube of ``sensor``."""
    return (sensor.size**3 + 7) // 8


def observation_space(
    sensor: VoxelSensor, bound: float = 1e4, history: int = 0, critic_sensor: VoxelSensor | None = None
) -> spaces.Dict:
    """The env's Dict space; ``history`` remembered control steps add the ``history`` key, a
    ``critic_sensor`` the ``critic_voxels`` key."""
    goal = spaces.Box(-bound, bound, (3,), np.float32)
    keys = {
        "observation": spaces.Box(-1.0, 1.0, (3,), np.float32),
        "voxels": spaces.Box(0, 255, (packed_size(sensor),), np.uint8),
        "achieved_goal": goal,
        "desired_goal": goal,
    }
    if check_int("env.history", history, 0) > 0:
        keys["history"] = spaces.Box(-HISTORY_CLIP, HISTORY_CLIP, (HISTORY_STEP * history,), np.float32)
    if critic_sensor is not None:
        keys["critic_voxels"] = spaces.Box(0, 255, (packed_size(critic_sensor),), np.uint8)
    return spaces.Dict(keys)


def history_length(space: spaces.Dict) -> int:
    """Control steps remembered by an observation space (0 without a ``history`` key)."""
    box = space.spaces.get("history") if isinstance(space, spaces.Dict) else None
    return 0 if box is None else box.shape[0] // HISTORY_STEP


class MotionHistory:
    """The last ``k`` displacements and actions of ``N`` robots, for the ``history`` key.

    :param k: control steps remembered
    :param step_length: a free control step ``v_sp t_c`` (a), the displacements' unit
    """

    def __init__(self, k: int, step_length: float) -> None:
        self.k = check_int("env.history", k, 1)
        if not step_length > 0:
            raise ValueError(f"MotionHistory: step_length = {step_length} must be > 0")
        self.step_length = float(step_length)
        self._last: np.ndarray | None = None

    def reset(self, pos: np.ndarray) -> None:
        """Start ``len(pos)`` fresh robots at ``pos`` (nothing remembered yet)."""
        self._last = np.array(pos, dtype=np.float64)
        self._moves = np.zeros((len(pos), self.k, 3))
        self._actions = np.zeros((len(pos), self.k, 2))

    @property
    def n_robots(self) -> int | None:
        return None if self._last is None else len(self._last)

    def record(self, pos: np.ndarray, actions: np.ndarray) -> None:
        """The robots took ``actions`` and are now at ``pos``."""
        if self._last is None:
            raise RuntimeError("MotionHistory.record before reset")
        self._moves = np.roll(self._moves, 1, axis=1)
        self._actions = np.roll(self._actions, 1, axis=1)
        self._moves[:, 0] = (pos - self._last) / self.step_length
        self._actions[:, 0] = actions
        self._last = np.array(pos, dtype=np.float64)

    def features(self, ori: np.ndarray) -> np.ndarray:
        """``(N, 5 k)`` float32: per step, the displacement in the current frame ``(p, q1, q2)``,
        clipped to :data:`HISTORY_CLIP`, then the action."""
        q1, q2 = frames(np.ascontiguousarray(ori, dtype=np.float64))
        basis = np.stack([ori, q1, q2], axis=1)  # (N, 3 axes, 3)
        local = np.clip(np.einsum("nij,nkj->nki", basis, self._moves), -HISTORY_CLIP, HISTORY_CLIP)
        return np.concatenate([local, self._actions], axis=2).reshape(len(ori), -1).astype(np.float32)


def pack_voxels(voxels: np.ndarray) -> np.ndarray:
    """``(N, n, n, n)`` 0/1 -> ``(N, ceil(n^3 / 8))`` uint8 (little bit order)."""
    return np.packbits(voxels.reshape(len(voxels), -1), axis=1, bitorder="little")


def unpack_voxels(packed: np.ndarray, size: int) -> np.ndarray:
    """Inverse of :func:`pack_voxels`."""
    flat = np.unpackbits(packed, axis=1, count=size**3, bitorder="little")
    return flat.reshape(len(packed), size, size, size)


def build_observation(
    pos: np.ndarray,
    ori: np.ndarray,
    voxels: np.ndarray,
    targets: np.ndarray,
    history: MotionHistory | None = None,
    critic_voxels: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """Batched observation dict from simulator state, sensed voxels, targets and, for a policy
    with memory, the robots' :class:`MotionHistory`; for an asymmetric critic, the cubes of its
    own sensor."""
    obs = {
        "observation": ori.astype(np.float32),
        "voxels": pack_voxels(voxels),
        "achieved_goal": pos.astype(np.float32),
        "desired_goal": np.asarray(targets, dtype=np.float32),
    }
    if history is not None:
        obs["history"] = history.features(ori)
    if critic_voxels is not None:
        obs["critic_voxels"] = pack_voxels(critic_voxels)
    return obs
