"""Baseline controllers that steer a batch of robots to their current targets.

- :class:`DirectSteering`: turn toward the target at the maximum rate, blind to obstacles;
- :class:`OracleRoute`: a route planned on the known voxelised scene
  (:mod:`microbot_rl.control.planning`), pursued with the same steering, replanned from where
  the robot is whenever it leaves the route's corridor.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from microbot_rl.control.follower import PathFollower
from microbot_rl.control.planning import plan_route
from microbot_rl.control.rollout import rollout
from microbot_rl.errors import check_int, check_range
from microbot_rl.world.paths import PolylinePath
from microbot_rl.world.robot import RobotParams, frames
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import FreeSpace
from microbot_rl.world.voxel_sensor import VoxelSensor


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

    def reset(self, pos: np.ndarray) -> None:
        """Stateless: nothing to forget."""

    def act(self, pos, ori, voxels, targets):
        return steer_towards(ori, targets - pos, self.physics)


def algorithm1_trace(samples: np.ndarray, d_s: float, physics: RobotParams, max_steps: int = 100_000) -> np.ndarray:
    """The path a noise-free robot steering perfectly traces when Algorithm 1 (look-ahead
    ``d_s``) feeds it targets along ``samples`` in free space: the preset path with its
    corners cut as Algorithm 1 cuts them. The oracle plans its route through this trace, so it
    is compared with the learned policy under the same high-level controller."""
    quiet = dataclasses.replace(physics, noise=False, flow=(0.0, 0.0, 0.0))
    follower = PathFollower(PolylinePath(samples), d_s, 1)
    start = samples[1] - samples[0]
    traj = rollout(
        DirectSteering(quiet),
        Scene(FreeSpace()),
        samples[:1],
        (start / np.linalg.norm(start))[None],
        quiet,
        VoxelSensor(),
        follower.targets,
        max_steps,
        done=follower.at_end,
    )
    return np.concatenate([traj[:, 0], samples[-1:]])


class OracleRoute:
    """Baseline that knows the whole scene: the targets of a robot that follows a planned
    collision-free route (:func:`~microbot_rl.control.planning.plan_route` through the preset
    path's waypoints, or from a start to a point target) by pursuit ``lookahead`` ahead, and
    replans a detour from where it actually is whenever noise or a collision pushes it more
    than ``corridor`` off the route. Steer toward the targets with :class:`DirectSteering`.

    :param scene: the known scene
    :param waypoints: the preset path's samples (or ``[start, target]``)
    :param n_robots: batch size
    :param lookahead: pursuit distance along the route (a)
    :param corridor: distance from the route (a) beyond which a detour is planned
    :param waypoint_spacing: spacing of the waypoints the route is planned through (a); None
        plans from the first waypoint to the last through the whole lumen (reach the end)
    :param resolution: voxel edge of the planning grid (a)
    :param clearance: decay length (a) of the soft cost that keeps routes off obstacles
    :param clearance_weight: its height (extra cost per a at contact)
    :param stall_steps: control steps without progress along the route (a robot pressed
        against an obstacle) after which a detour is planned from where it is
    :param max_voxels: voxel budget of a whole-lumen plan; the resolution is coarsened to it
    """

    def __init__(
        self,
        scene: Scene,
        waypoints: np.ndarray,
        n_robots: int,
        lookahead: float = 4.0,
        corridor: float = 3.0,
        waypoint_spacing: float | None = 10.0,
        resolution: float = 1.0,
        clearance: float = 2.0,
        clearance_weight: float = 4.0,
        stall_steps: int = 15,
        max_voxels: float = 8e6,
    ) -> None:
        self.scene = scene
        self.lookahead = check_range("oracle.lookahead", lookahead, 0.0, low_inclusive=False)
        self.corridor = check_range("oracle.corridor", corridor, 0.0, low_inclusive=False)
        self.resolution = check_range("oracle.resolution", resolution, 0.1, 5.0)
        self.clearance = check_range("oracle.clearance", clearance, 0.0)
        self.clearance_weight = check_range("oracle.clearance_weight", clearance_weight, 0.0)
        self.stall_steps = check_int("oracle.stall_steps", stall_steps, 1)
        wp = PolylinePath(waypoints)
        if waypoint_spacing is None:  # only the end matters: plan through the whole lumen
            low, high = scene.vessel.bounds()
            # A whole wide vessel at a fine resolution is 10^7-10^8 voxels: coarsen to a
            # budget (R50 H500: 0.86 a), which still resolves the gaps between RBCs there.
            resolution = max(resolution, float(np.prod(high - low) / max_voxels) ** (1 / 3))
            route = plan_route(
                scene,
                wp.point(np.array([0.0, wp.q_end])),
                resolution,
                clearance=clearance,
                box=(low, high),
                clearance_weight=clearance_weight,
            )
        else:
            spacing = check_range("oracle.waypoint_spacing", waypoint_spacing, 0.5)
            coarse = wp.point(np.append(np.arange(0.0, wp.q_end, spacing), wp.q_end))
            route = plan_route(scene, coarse, resolution, clearance=clearance, clearance_weight=clearance_weight)
        self.route = PathFollower(PolylinePath(route), lookahead, n_robots, spacing=0.5)
        self.detours: list = [None] * n_robots
        self.replans = 0
        self._last_index = np.zeros(n_robots, dtype=np.int64)
        self._stalled = np.zeros(n_robots, dtype=np.int64)

    @property
    def finished_index(self) -> int:
        return self.route.finished_index

    @property
    def index(self) -> np.ndarray:
        return self.route.index

    def targets(self, pos: np.ndarray) -> np.ndarray:
        out = self.route.targets(pos).copy()
        samples = self.route.samples
        moved = self.route.index > self._last_index
        self._stalled = np.where(moved, 0, self._stalled + 1)
        self._last_index = self.route.index.copy()
        for b in range(len(pos)):
            det = self.detours[b]
            if det is not None:
                if np.linalg.norm(pos[b] - det.samples[-1]) < 2.0:
                    self.detours[b] = det = None
                else:
                    out[b] = det.targets(pos[b : b + 1])[0]
                    continue
            i = self.route.index[b]
            window = samples[max(i - 40, 0) : i + 1]
            off = np.min(np.linalg.norm(window - pos[b], axis=1)) > self.corridor
            stalled = self._stalled[b] >= self.stall_steps and i < self.finished_index
            if off or stalled:
                self._stalled[b] = 0
                rejoin = samples[min(i + (20 if stalled else 10), len(samples) - 1)]
                plan = plan_route(
                    self.scene,
                    np.array([pos[b], rejoin]),
                    self.resolution,
                    clearance=self.clearance,
                    clearance_weight=self.clearance_weight,
                )
                self.detours[b] = PathFollower(PolylinePath(plan), self.lookahead, 1, 0.5)
                self.replans += 1
                out[b] = self.detours[b].targets(pos[b : b + 1])[0]
        return out

    def at_end(self, pos: np.ndarray, tolerance: float = 3.0) -> np.ndarray:
        return self.route.at_end(pos, tolerance)


class PointRouteOracle:
    """The route oracle for point targets: each robot follows its own :class:`OracleRoute`
    from its start to its target (planned on the known scene, replanned as it goes), steered
    by :func:`steer_towards`. The low-level table's reference: what knowing the map buys on
    the episodes a policy is scored on.

    Use :meth:`route_targets` as the rollout's ``targets`` and the oracle as its controller.

    :param physics: robot parameters of the episodes (its ``w_max``, ``t_c`` steer)
    :param sensor: unused (it reads the map, not the sensor); kept so the oracle is scored with
        the same sensor and physics as a loaded policy
    :param oracle: keyword arguments of :class:`OracleRoute` (``lookahead``, ``corridor`` ...)
    """

    needs_voxels = False

    def __init__(self, physics: RobotParams | None = None, sensor: VoxelSensor | None = None, **oracle) -> None:
        self.physics = physics or RobotParams()
        self.sensor = sensor or VoxelSensor()
        self.oracle = oracle

    def route_targets(self, scene: Scene, starts: np.ndarray, goals: np.ndarray):
        """Plan every robot's route; returns ``targets(pos) -> (N, 3)`` for :func:`rollout`."""
        routes = [OracleRoute(scene, np.array([s, g]), 1, **self.oracle) for s, g in zip(starts, goals, strict=True)]

        def targets(pos: np.ndarray) -> np.ndarray:
            return np.concatenate([r.targets(pos[b : b + 1]) for b, r in enumerate(routes)])

        return targets

    def reset(self, pos: np.ndarray) -> None:
        """Stateless: nothing to forget."""

    def act(self, pos, ori, voxels, targets):
        return steer_towards(ori, targets - pos, self.physics)
