"""Baseline controllers that steer a batch of robots to their current targets.

- :class:`DirectSteering`: turn toward the target at the maximum rate, blind to obstacles;
- :class:`OraclePlanner`: a shortest path on the known voxelised scene (scikit-image's
  minimum-cost-path Dijkstra, 26-connected), followed by the same steering.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import binary_dilation
from skimage.graph import MCP_Geometric

from microbot_rl.errors import check_int, check_range
from microbot_rl.world.robot import RobotParams, frames
from microbot_rl.world.scene import Scene


def steer_towards(ori: np.ndarray, direction: np.ndarray, physics: RobotParams) -> np.ndarray:
    """Controls that turn ``p`` toward ``direction`` as fast as allowed, without overshoot:
    the turn axis is the target's bearing in the ``(q1, q2)`` plane, the rate
    ``min(1, angle / (w_max t_c))``."""
    q1, q2 = frames(np.ascontiguousarray(ori))
    a0 = np.sum(direction * ori, axis=1)
    a1 = np.sum(direction * q1, axis=1)
    a2 = np.sum(direction * q2, axis=1)
    lateral = np.hypot(a1, a2)
    angle = np.arctan2(lateral, a0)
    rate = np.minimum(1.0, angle / max(physics.w_max * physics.t_c, 1e-12))
    safe = np.where(lateral > 1e-12, lateral, 1.0)
    u = np.stack([a1 / safe, a2 / safe], axis=1) * rate[:, None]
    u[(lateral <= 1e-12) & (a0 < 0)] = [1.0, 0.0]  # exactly behind: any turn will do
    return u


class DirectSteering:
    """Baseline: always turn toward the target, ignoring obstacles."""

    needs_voxels = False

    def __init__(self, physics: RobotParams) -> None:
        self.physics = physics

    def act(self, pos, ori, voxels, targets):
        return steer_towards(ori, targets - pos, self.physics)


class OraclePlanner:
    """Baseline that knows the whole scene: plan a shortest free path to the target on a
    voxel grid around robot and target, re-planned every ``replan_every`` steps or when the
    target moved, and steer toward the path point ``lookahead`` ahead.

    :param resolution: voxel edge of the planning grid (a)
    :param margin: grid padding around the robot-target box (a)
    :param clearance: obstacles are grown by this many voxels, so the path keeps clear of
        them and the turning robot does not snag on corners
    """

    needs_voxels = False

    def __init__(
        self,
        scene: Scene,
        physics: RobotParams,
        resolution: float = 1.0,
        margin: float = 12.0,
        lookahead: float = 4.0,
        replan_every: int = 5,
        clearance: int = 1,
    ) -> None:
        self.scene = scene
        self.physics = physics
        self.resolution = check_range("oracle.resolution", resolution, 0.1, 5.0)
        self.margin = check_range("oracle.margin", margin, 0.0)
        self.lookahead = check_range("oracle.lookahead", lookahead, 0.0)
        self.replan_every = check_int("oracle.replan_every", replan_every, 1)
        self.clearance = check_int("oracle.clearance", clearance, 0)
        self._plans: dict[int, tuple[np.ndarray, np.ndarray, int]] = {}

    def plan(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """Waypoints of a shortest free path from ``start`` to ``goal`` (lab frame)."""
        h = self.resolution
        low = np.minimum(start, goal) - self.margin
        shape = np.ceil((np.maximum(start, goal) + self.margin - low) / h).astype(int) + 1
        axes = [low[d] + h * np.arange(shape[d]) for d in range(3)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
        blocked = self.scene.blocked(grid)
        if self.clearance:
            blocked = binary_dilation(blocked, iterations=self.clearance)
        cost = np.where(blocked, np.inf, 1.0)
        s = tuple(np.clip(np.round((start - low) / h).astype(int), 0, shape - 1))
        g = tuple(np.clip(np.round((goal - low) / h).astype(int), 0, shape - 1))
        cost[s] = cost[g] = 1.0
        mcp = MCP_Geometric(cost, fully_connected=True)
        mcp.find_costs([s], [g])
        try:
            idx = np.array(mcp.traceback(g))
        except ValueError:  # unreachable: head straight for it
            return np.array([start, goal])
        return low + idx * h

    def act(self, pos, ori, voxels, targets):
        direction = np.empty_like(pos)
        for b in range(len(pos)):
            plan = self._plans.get(b)
            if (
                plan is None
                or plan[2] >= self.replan_every
                or np.linalg.norm(plan[1] - targets[b]) > 2.0
            ):
                plan = (self.plan(pos[b], targets[b]), targets[b].copy(), 0)
            path, goal, age = plan
            self._plans[b] = (path, goal, age + 1)
            d = np.linalg.norm(path - pos[b], axis=1)
            nearest = int(np.argmin(d))
            ahead = nearest + int(math.ceil(self.lookahead / self.resolution))
            direction[b] = path[min(ahead, len(path) - 1)] - pos[b]
        return steer_towards(ori, direction, self.physics)
