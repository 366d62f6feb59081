"""The time-optimal reference: the fastest a robot of swimming speed ``v_sp`` can go from a
start to a goal through a known steady flow and geometry (a Zermelo navigation problem).

The free space (robot centres where :meth:`Scene.blocked` is false) is voxelised at
``resolution`` (a) over a box. Each voxel is joined to its 26 neighbours that are free too; the
directed edge from voxel centre ``x`` to ``x + d`` (length ``L = |d|``, direction
``t = d / L``) costs the travel time ``L / g``, with ``g`` the Zermelo ground speed along ``t``
in the flow ``u`` at the edge's midpoint: the robot heads so that its ground velocity
``v_sp p + u`` points along ``t``, which gives
``g = u . t + sqrt((u . t)^2 - |u|^2 + v_sp^2)`` (:func:`~microbot_rl.control.flow.ground_speed`).
Along the flow ``g = v_sp + u . t``; the first-order cost ``L / (v_sp + u . t)`` would let a
robot cross the flow for free and zig-zag upstream faster than ``v_sp - |u|``. An edge with no
``g > 0`` is missing (the flow outruns the robot that way). The arrival time at every voxel
is Dijkstra's shortest path on this directed graph (``scipy.sparse.csgraph``): a discrete
travel-time field. Its error is that of a 26-connected grid path: none along an axis or a
diagonal, up to ~13 % longer than the straight line between them. Efficiency of a controller
is then its time over :attr:`TravelTime.time`.

Flows faster than the robot. Where ``|u| > v_sp`` the ground velocity can point only within the
cone of half-angle ``asin(v_sp / |u|)`` about the flow; the 26 neighbour directions lie 35-45°
apart, so in a flow of ``|u| > sqrt(2) v_sp`` not aligned with the grid no edge is feasible and
a point the robot reaches in fact comes out unreachable. ``reach = 2`` joins each voxel to
every voxel of the ``5^3`` block about it along a primitive offset (98 directions, at most
~20° apart, each edge checked free at points ``<= resolution / 2`` apart along it), which resolves
the cone for ``|u|`` up to ~3 ``v_sp``.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from microbot_rl.control.flow import ground_speed
from microbot_rl.errors import check_int, check_range
from microbot_rl.world.flow import VelocityField


def stencil(reach: int = 1) -> np.ndarray:
    """The edge offsets of the grid: every primitive integer vector (components' gcd 1) with
    components in ``[-reach, reach]`` and a positive first nonzero component (the others are
    their negatives); ``reach = 1``: the 13 of the 26 neighbours."""
    span = range(-reach, reach + 1)
    offsets = [
        (dx, dy, dz) for dx in span for dy in span for dz in span if (dx, dy, dz) > (0, 0, 0) and math.gcd(dx, dy, dz) == 1
    ]
    return np.array(offsets, dtype=np.int64)


#: The 13 neighbour offsets with a positive first nonzero component (the other 13 are their negatives).
_OFFSETS = stencil(1)


class TravelTime(NamedTuple):
    """The time-optimal reference between two points.

    :ivar time: the fastest time from start to goal (tau); inf where the goal is unreachable
    :ivar path: the fastest path's voxel centres ``(k, 3)`` (a), start first; empty if unreachable
    :ivar field: the arrival time at every voxel of the grid (tau; inf where blocked or unreachable)
    :ivar low: the grid's first voxel centre (a)
    :ivar resolution: the voxel size (a)
    """

    time: float
    path: np.ndarray
    field: np.ndarray
    low: np.ndarray
    resolution: float


def time_optimal(
    scene: Any,
    flow: VelocityField,
    v_sp: float,
    start: np.ndarray,
    goal: np.ndarray,
    resolution: float = 1.0,
    box: tuple[np.ndarray, np.ndarray] | None = None,
    reach: int | None = 1,
) -> TravelTime:
    """The fastest route from ``start`` to ``goal`` (module doc).

    :param scene: anything with ``blocked(points)`` (a :class:`~microbot_rl.world.scene.Scene`)
        and, without ``box``, ``vessel.bounds()``
    :param flow: the steady flow (a/tau)
    :param v_sp: the robot's swimming speed (a/tau)
    :param start: the start point (a); snapped to the nearest free voxel
    :param goal: the goal point (a); snapped to the nearest free voxel
    :param resolution: the voxel size (a)
    :param box: ``(low, high)`` of the grid (a); default: the vessel's bounds
    :param reach: the stencil (:func:`stencil`): 1, the 26 neighbours; 2, 98 directions for
        flows faster than the robot (module doc); None: 1 where the flow at every free voxel
        is at most ``sqrt(2) v_sp`` (its cone, >= 45°, always holds a neighbour direction), else 2
    :raises ValueError: where the start or the goal has no free voxel near it
    """
    v_sp = check_range("time_optimal: v_sp", v_sp, 0.0, low_inclusive=False, argument=True)
    h = check_range("time_optimal: resolution", resolution, 0.1, 10.0, argument=True)
    low, high = box if box is not None else scene.vessel.bounds()
    low = np.asarray(low, dtype=np.float64)
    shape = tuple(int(n) for n in np.ceil((np.asarray(high, dtype=np.float64) - low) / h).astype(np.int64) + 1)
    axes = [low[d] + h * np.arange(shape[d]) for d in range(3)]
    centres = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    free = ~np.asarray(scene.blocked(centres), dtype=bool)
    ids = np.full(shape, -1, dtype=np.int64)
    cells = np.argwhere(free)
    ids[tuple(cells.T)] = np.arange(len(cells))
    if reach is None:
        fastest = float(np.linalg.norm(flow.velocity(low + cells * h), axis=-1).max(initial=0.0))
        reach = 1 if fastest <= math.sqrt(2.0) * v_sp else 2
    reach = check_int("time_optimal: reach", reach, 1, 3, argument=True)
    rows, cols, times = [], [], []
    for off in _OFFSETS if reach == 1 else stencil(reach):
        nxt = cells + off
        inside = np.all((nxt >= 0) & (nxt < np.array(shape)), axis=1)
        a, b = cells[inside], nxt[inside]
        both = free[tuple(b.T)]
        a, b = a[both], b[both]
        length = h * float(np.linalg.norm(off))
        if np.abs(off).max() > 1:  # a long edge: free all along, not only at its ends
            for w in np.linspace(0.0, 1.0, int(np.ceil(2.0 * length / h)) + 1)[1:-1]:
                clear = ~np.asarray(scene.blocked(low + (a + w * off) * h), dtype=bool)
                a, b = a[clear], b[clear]
        t = off / np.linalg.norm(off)
        mid = low + (a + 0.5 * off) * h
        u = flow.velocity(mid)
        ia, ib = ids[tuple(a.T)], ids[tuple(b.T)]
        for sign, src, dst in ((1.0, ia, ib), (-1.0, ib, ia)):
            speed = ground_speed(np.broadcast_to(sign * t, u.shape), u, v_sp)
            ok = speed > 0
            rows.append(src[ok])
            cols.append(dst[ok])
            times.append(length / speed[ok])
    n = len(cells)
    graph = csr_matrix((np.concatenate(times), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    s, g = (_nearest_free(cells, ids, low, h, p, what) for p, what in ((start, "start"), (goal, "goal")))
    dist, pred = dijkstra(graph, directed=True, indices=s, return_predecessors=True)
    field = np.full(shape, np.inf)
    field[tuple(cells.T)] = dist
    if not np.isfinite(dist[g]):
        return TravelTime(float("inf"), np.zeros((0, 3)), field, low, h)
    chain = [g]
    while chain[-1] != s:
        chain.append(int(pred[chain[-1]]))
    path = low + cells[np.array(chain[::-1])] * h
    return TravelTime(float(dist[g]), path, field, low, h)


def _nearest_free(cells: np.ndarray, ids: np.ndarray, low: np.ndarray, h: float, point: np.ndarray, what: str) -> int:
    idx = np.round((np.asarray(point, dtype=np.float64) - low) / h).astype(np.int64)
    if np.all(idx >= 0) and np.all(idx < ids.shape) and ids[tuple(idx)] >= 0:
        return int(ids[tuple(idx)])
    if len(cells) == 0:
        raise ValueError(f"time_optimal: no free voxel in the grid for the {what}")
    k = int(np.argmin(np.sum((cells - idx) ** 2, axis=1)))
    if np.sum((cells[k] - idx) ** 2) * h * h > 36.0:
        raise ValueError(f"time_optimal: the {what} {np.asarray(point).tolist()} is more than 6 a from any free voxel")
    return k
