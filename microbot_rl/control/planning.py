"""Shortest paths and cost-to-go on the known scene (the oracle's map, and Fig. 5's V_est).

The free space is voxelised at ``resolution``: a voxel is blocked where a robot *centre* would
collide (:meth:`Scene.blocked` already pads every obstacle by the robot radius), so a path
through free voxels keeps the robot's padded centre free. On top of that, a soft clearance
cost ``1 + clearance_weight * exp(-d / clearance)`` (``d``: distance to the nearest blocked
voxel, from ``scipy.ndimage.distance_transform_edt``) keeps paths off the obstacles where
there is room, without closing narrow gaps as a hard dilation would. Dijkstra on the
26-connected grid is scikit-image's ``MCP_Geometric`` (compiled, geometric edge lengths): a
maintained implementation, where a Python Dijkstra over ~10^5 voxels would take seconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt
from skimage.graph import MCP_Geometric

from microbot_rl.errors import check_range
from microbot_rl.world.scene import Scene


@dataclass(frozen=True)
class PlanningGrid:
    """The voxelised box ``[low, low + h * shape)`` of a scene, with its traversal costs."""

    low: np.ndarray
    resolution: float
    blocked: np.ndarray  # (nx, ny, nz) bool
    cost: np.ndarray  # (nx, ny, nz), inf where blocked

    @classmethod
    def build(
        cls,
        scene: Scene,
        low: np.ndarray,
        high: np.ndarray,
        resolution: float = 1.0,
        clearance: float = 2.0,
        clearance_weight: float = 4.0,
        hard_margin: float = 0.5,
    ) -> PlanningGrid:
        """Voxelise ``scene`` over the box ``[low, high]``; voxels closer than ``hard_margin``
        (a) to a blocked one are blocked too, so the straight segments between free voxel
        centres stay free (a gap narrower than that is impassable with Brownian noise anyway)."""
        h = check_range("oracle.resolution", resolution, 0.1, 5.0)
        low = np.asarray(low, dtype=np.float64)
        shape = np.ceil((np.asarray(high, dtype=np.float64) - low) / h).astype(int) + 1
        blocked = scene.blocked(_centres(low, h, shape))
        cost = np.ones(blocked.shape)
        if blocked.any():
            d = distance_transform_edt(~blocked) * h
            if clearance > 0:
                cost += clearance_weight * np.exp(-d / clearance)
            # A free voxel next to a blocked one (d = h) is dropped too when h > hard_margin:
            # the diagonal between two free centres may clip a blocked corner otherwise.
            blocked = d <= max(hard_margin, h) - 1e-9 if h <= hard_margin else d <= h
        cost[blocked] = np.inf
        return cls(low, h, blocked, cost)

    def centres(self) -> np.ndarray:
        """The voxel centres ``(nx, ny, nz, 3)`` (lab frame)."""
        return _centres(self.low, self.resolution, self.blocked.shape)

    def index(self, points: np.ndarray) -> np.ndarray:
        """Nearest voxel indices ``(..., 3)`` of ``points``, clipped to the grid."""
        idx = np.round((np.asarray(points) - self.low) / self.resolution).astype(int)
        return np.clip(idx, 0, np.array(self.blocked.shape) - 1)

    def point(self, idx: np.ndarray) -> np.ndarray:
        return self.low + np.asarray(idx) * self.resolution

    def nearest_free(self, point: np.ndarray, radius: float = 6.0) -> np.ndarray | None:
        """Index of the free voxel nearest ``point`` within ``radius`` (a), or None."""
        c = self.index(point)
        r = int(np.ceil(radius / self.resolution))
        lo = np.maximum(c - r, 0)
        hi = np.minimum(c + r + 1, self.blocked.shape)
        sub = ~self.blocked[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]]
        free = np.argwhere(sub)
        if len(free) == 0:
            return None
        free = free + lo
        return free[np.argmin(np.sum((free - c) ** 2, axis=1))]


def _centres(low: np.ndarray, h: float, shape) -> np.ndarray:
    axes = [low[d] + h * np.arange(shape[d]) for d in range(3)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)


def shortest_path(grid: PlanningGrid, start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
    """Waypoints ``(k, 3)`` (lab frame) of the cheapest free path from ``start`` to ``goal``, or
    None if none exists. Blocked end points are moved to the nearest free voxel."""
    s = grid.nearest_free(start)
    g = grid.nearest_free(goal)
    if s is None or g is None:
        return None
    mcp = MCP_Geometric(grid.cost, fully_connected=True)
    costs, _ = mcp.find_costs([tuple(s)], [tuple(g)])
    if not np.isfinite(costs[tuple(g)]):
        return None
    return grid.point(np.array(mcp.traceback(tuple(g))))


def cost_to_go(grid: PlanningGrid, goal: np.ndarray, clearance_free: bool = True) -> np.ndarray:
    """Shortest free-path length (a) from every voxel to ``goal`` (inf where unreachable).

    With ``clearance_free`` the lengths are pure geometry (unit cost per a on free voxels),
    as Fig. 5's ``V_est`` needs; otherwise the grid's clearance-weighted costs.
    """
    g = grid.nearest_free(goal)
    cost = np.where(grid.blocked, np.inf, 1.0) if clearance_free else grid.cost
    if g is None:
        return np.full(grid.blocked.shape, np.inf)
    costs, _ = MCP_Geometric(cost, fully_connected=True).find_costs([tuple(g)])
    return costs * grid.resolution


def sensed_route(
    scene: Scene, p: np.ndarray, target: np.ndarray, sensed_range: float, resolution: float, min_progress: float
) -> np.ndarray | None:
    """A route ``(k, 3)`` from ``p`` through the free space within ``sensed_range`` (a) of it, on
    a grid of ``resolution`` (a), to the reachable point nearest ``target``; None where no
    reachable point is ``min_progress`` (a) nearer ``target`` than ``p`` is. What a robot that
    senses that sphere could plan (the sensed recovery rule, and guided exploration in training).
    """
    grid = PlanningGrid.build(scene, p - sensed_range, p + sensed_range, resolution, clearance=1.0)
    points = grid.centres()
    cost = np.where(np.linalg.norm(points - p, axis=-1) > sensed_range, np.inf, grid.cost)
    start = grid.nearest_free(p, radius=2.0)
    if start is None:
        return None
    mcp = MCP_Geometric(cost, fully_connected=True)
    costs, _ = mcp.find_costs([tuple(start)])
    reachable = np.isfinite(costs)
    gap = np.where(reachable, np.linalg.norm(points - target, axis=-1), np.inf)
    best = np.unravel_index(np.argmin(gap), gap.shape)
    if gap[best] > np.linalg.norm(p - target) - min_progress:
        return None
    return grid.point(np.array(mcp.traceback(best)))


def carrot_index(route: np.ndarray, index: int, pos: np.ndarray, carrot: float) -> int:
    """The route point a robot at ``pos`` steers to: from ``index`` (never back), the first one
    at least ``carrot`` (a) away, or the route's end."""
    while index < len(route) - 1 and np.linalg.norm(route[index] - pos) < carrot:
        index += 1
    return index


def plan_route(
    scene: Scene,
    waypoints: np.ndarray,
    resolution: float = 1.0,
    margin: float = 10.0,
    clearance: float = 2.0,
    hard_margin: float = 0.5,
    box: tuple[np.ndarray, np.ndarray] | None = None,
    clearance_weight: float = 4.0,
    max_skip: int = 3,
) -> np.ndarray:
    """A collision-free route through ``waypoints`` (a preset path's samples, or a start and a
    target): consecutive waypoints are joined by shortest free paths planned in a box around
    each leg (or in ``box`` for every leg), each leg starting where the last one ended.

    A waypoint inside an RBC, or in a pocket the leg cannot reach, is skipped: the leg goes on
    to one of the next ``max_skip`` waypoints instead, in a box twice as wide. Only where none
    of those is reachable is the leg a straight segment (the robot will try).
    """
    pts = np.asarray(waypoints, dtype=np.float64)
    route = [pts[:1]]
    here, j = pts[0], 1
    while j < len(pts):
        leg, k = None, j
        for k in range(j, min(j + max_skip + 1, len(pts))):
            wide = margin * (2.0 if k > j else 1.0)
            low, high = box if box is not None else (np.minimum(here, pts[k]) - wide, np.maximum(here, pts[k]) + wide)
            grid = PlanningGrid.build(scene, low, high, resolution, clearance, clearance_weight, hard_margin)
            leg = shortest_path(grid, here, pts[k])
            if leg is not None and len(leg) > 1:
                break
            leg = None
        if leg is None:
            route.append(pts[j][None])
            here, j = pts[j], j + 1
        else:
            route.append(leg[1:])
            here, j = leg[-1], k + 1
    return np.concatenate(route)
