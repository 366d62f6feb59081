"""Red blood cells carried by the blood flow (``world.rbc_motion.mode = flow``), never overlapping.

**Segments.** The flow is Hagen-Poiseuille along straight *pieces*: the straight vessel is one
piece from ``(0, 0, 0)`` to ``(0, 0, H)``; a :class:`~microbot_rl.world.network.VesselNetwork` has
its :attr:`pieces` (consecutive pieces of an edge meet at its centreline's vertices). An RBC's state
is its piece ``p``, its axial coordinate ``s`` along the piece's unit axis ``e`` from its start
``A`` and its offset ``o`` perpendicular to the axis: centre ``A + s e + o``.

**Advection.** Each control step an RBC is offered the move ``ds = w t_c`` along its piece, with
``w = 2 U (1 - |o|^2 / R^2)`` the Poiseuille profile of its piece at its centre (``U = Q / (pi
R^2)``, ``Q`` the edge flow of the Hagen-Poiseuille solve, ``R`` the local radius): the flow
field's velocity at the centre (:class:`~microbot_rl.world.flow.PoiseuilleTube`,
:class:`~microbot_rl.world.flow.NetworkFlow` away from junctions). Along a tapering piece the
fractional radius ``|o| / R`` is kept (the streamlines of a slowly tapering tube); at a vertex
of a curved centreline the offset is turned by the rotation that takes one piece's axis into the
next, then brought into the next piece's *room* (below). RBCs keep their axis in the lab frame
(they are not turned by the vorticity: a turning RBC would sweep a new volume each step and jam
more often; the placed orientations are isotropic), except in the relief moves near a junction.

**Room.** An offset is in a piece's room if the RBC's bounding cylinder, its centre anywhere
within the lattice's ``delta`` of ``A + s e + o``, lies in the piece's tube (its radius over
the cylinder's axial reach, less the wall padding): the largest distance of the cylinder's two
rims from the axis (each rim projects across the axis into an ellipse; sampled at
``_RIM_SAMPLES`` points and raised by the sampling's error bound). An offset out of the room is
scaled towards the axis just into it (bisection: that distance is convex in the scale). In the
room, an RBC carried along a piece of constant radius never meets the wall.

**Junctions** (the flux-weighted rule of discrete RBC network models: each daughter receives the
parent's discharge hematocrit, no phase separation). An RBC on the last piece before a junction
has a daughter drawn among the edges that carry flow away from the node, with probability
proportional to their flows among those whose tube holds the RBC on its axis (none: it waits at
the node); the draw is kept until the RBC has crossed, so a branch that is momentarily full does
not lose its share. *Lanes:* in a real bifurcation the RBCs that enter a daughter are those on
the streamlines that end in it, on its side of the flow divider; rigid RBCs that cross into the
daughter on the far side must pass through those going the other way, and lock there for good.
So each step an RBC first tries its move steered towards its daughter's side (the direction
across the parent in which the flow turns into it), at most ``STEER`` off its streamline, until
its bounding cylinder lies wholly on that side of the parent's axis; and an RBC that reaches the
node on the far side of the axis from its daughter takes instead the daughter that turns most
towards it (among those it fits), which keeps the lanes apart where steering was blocked. When
its centre passes its edge's end node it continues into the daughter without a jump: from where
it meets the parent's end plane, by the rest of its move along the daughter's flow, in the
daughter's coordinates (its axial coordinate may start a little behind the node); there it
*converges* into the daughter's room, moved towards the axis by at most ``STEER`` off its path
per move (the crossing, and the first try of each move near the junction), as streamlines
converge into a narrower tube, rather than jumping into it; if that place is taken, up to
``tries`` random places of that cross-section (drawn as at an inlet, brought into the room) are
tried. Near a junction (its centre within its bounding radius plus the piece's radius of a node
where edges meet), an RBC whose moves all fail, also as a train (below), tries up to ``tries``
*relief moves*: the move's length in a random direction, the first half within ``SLIP_ANGLE`` of
the streamline, the rest in any direction (one back upstream stays on its edge), each brought
into the room and with the RBC's axis turned by up to ``TILT``: rigid discs interlock where three
vessels meet, and deformable RBCs squeeze past each other there.

**Outlets and inlets.** An RBC that would pass ``L - e`` on an outlet piece (``e``: how far its
conservative raster reaches along the axis, plus the wall padding and a voxel, so it never pokes
through the end plane) leaves and re-enters at an inlet chosen with probability proportional to
its inflow, ``e`` plus the rest of its move inside the inlet's end plane, at a random place of the
cross-section: the radius drawn with the density of the flux through it, ``(1 - r^2 / R^2) r``,
the azimuth uniform, brought into the room; up to ``tries`` places, else it waits at the outlet. The number of RBCs is
conserved.

**No overlap.** A move is accepted only if the RBC's conservative raster (the placement's
invariant, :mod:`~microbot_rl.world.rbc_placement`, voxel ``placement_voxel``) shares no voxel
with another RBC's and lies in the lumen, and no robot centre lies in its padded shape. Cheaper
tests decide first, each sufficient: two RBCs whose bounding spheres, or bounding cylinders
(separating axes: the centre line, both symmetry axes and their cross product), are apart share
no voxel; an RBC whose bounding sphere lies in the lumen shrunk by the wall padding (in a straight
vessel: its bounding cylinder; in a network: its bounding box inside one convex piece) has its
raster in the lumen. Only the rest is rasterised, in the overlap of the two boxes. A move that
fails is shortened to a half, then a quarter; one whose full move met the wall is then tried
again lifted ``0.5 a`` towards the axis (the three moves, then the lift alone: the wall lift
that keeps a cell-free layer in real vessels). An RBC whose full move an RBC that has not moved
this step stops (its *leader*) then moves as a *train* with it: its moves are tried with the
leader left out, and if one fits, the leader's moves with the RBC at its new place; a leader
stopped in turn by another that has not moved brings that one in, up to ``TRAIN`` RBCs; if the
RBC at the front of the train finds a move every RBC keeps its move, else every RBC goes back
(each new place passes the exact test against the others' places at that moment). Physically
all RBCs move at once: a sequential sweep alone would leave two RBCs that each stand in the
other's way (typically one just past a node, the other still in the parent but ahead of it along
the daughter) waiting for good, though their new places are apart. Near a junction the relief
moves follow; else the RBC waits this step (a jammed RBC waits).
RBCs move one at a time, downstream first (by their distance along the flow from an inlet), so an
RBC moves into the room its leader has just left. Neighbours come from a hash of the centres
(cells of twice the largest bounding radius), kept up to date move by move.

**Grids.** After the moves, :meth:`Scene.update_moved <microbot_rl.world.scene.Scene.update_moved>`
brings the scene's query grids up to date incrementally; the robots' collisions and sensor read
them as for still RBCs.
"""

from __future__ import annotations

import heapq
import math
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from microbot_rl.errors import ConfigError, check_int, check_range
from microbot_rl.world.flow import NetworkFlow, PoiseuilleTube, VelocityField
from microbot_rl.world.rbc import H_PAD_FACTOR, HALF_HEIGHT, RIM_RADIUS, RIM_SLOPE, padded_extent, rbc_contains
from microbot_rl.world.rbc_placement import OccupancyGrid, footprint_box
from microbot_rl.world.round_cones import HEADER, PIECE, piece_contains
from microbot_rl.world.scene import ROBOT_RADIUS, Scene
from microbot_rl.world.vessel import NETWORK, STRAIGHT, StraightVessel, lumen_outside

#: Columns of the piece table: start A (3), unit axis e (3), length, radii at both ends, flow Q
#: (signed along e), previous and next piece of the same edge (-1: none), the node at each end
#: (-1: an interior vertex), the edge, and the downstream key's base.
_A, _E, _LEN, _R0, _R1, _Q, _PREV, _NEXT, _NODE_A, _NODE_B, _EDGE, _BASE = 0, 3, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15
_WIDTH = 16
#: Outcomes of a walk along the pieces.
_INSIDE, _JUNCTION, _EXIT = 0, 1, 2
#: What a trial pose meets.
_FITS, _ROBOT, _WALL, _RBC = 0, 1, 2, 3
#: Points sampled on each rim of an RBC's bounding cylinder to find how far it reaches from an axis.
_RIM_SAMPLES = 32


class FlowSegments(NamedTuple):
    """The pieces the RBCs are carried along, and where they go at nodes (module doc).

    :ivar pieces: ``(P, 16)`` piece table (columns: the module's ``_A`` ... ``_BASE``)
    :ivar out_start: ``(N + 1,)`` per node, its range in the ``out_*`` arrays
    :ivar out_piece: the piece an RBC enters when it leaves the node by that edge
    :ivar out_dir: +1: it enters at the piece's start moving along ``e``; -1: at its end, against ``e``
    :ivar out_weight: the edge's flow away from the node (a^3/tau)
    :ivar outlet: ``(N,)`` an RBC reaching this node leaves and re-enters at an inlet
    :ivar in_piece: the first piece of each inlet, as ``out_piece``
    :ivar in_dir: how it is entered, as ``out_dir``
    :ivar in_weight: each inlet's inflow (a^3/tau)
    :ivar junction: ``(N,)`` the node joins two or more edges (the junction rule's relief applies near it)
    """

    pieces: np.ndarray
    out_start: np.ndarray
    out_piece: np.ndarray
    out_dir: np.ndarray
    out_weight: np.ndarray
    outlet: np.ndarray
    in_piece: np.ndarray
    in_dir: np.ndarray
    in_weight: np.ndarray
    junction: np.ndarray


def _refuse(vessel: Any, flow: VelocityField | None) -> None:
    if isinstance(flow, PoiseuilleTube) and isinstance(vessel, StraightVessel):
        return
    if isinstance(flow, NetworkFlow) and hasattr(vessel, "pieces"):
        return
    if isinstance(vessel, StraightVessel) or hasattr(vessel, "pieces"):
        raise ConfigError(
            "world.flow.kind",
            "uniform" if flow is None or flow.uniform else type(flow).__name__,
            "poiseuille with world.rbc_motion.mode = flow (RBCs follow the vessel's Hagen-Poiseuille flow)",
        )
    raise ConfigError(
        "world.rbc_motion.mode",
        "flow",
        f"still or brownian in a {type(vessel).__name__} (flow: straight vessels and networks)",
    )


def flow_segments(vessel: Any, flow: VelocityField | None) -> FlowSegments:
    """The segments of ``vessel`` with the flows of ``flow``: a straight vessel in a
    :class:`PoiseuilleTube`, or a network in its :class:`NetworkFlow`.

    :raises ConfigError: naming ``world.flow.kind`` (no Poiseuille flow) or
        ``world.rbc_motion.mode`` (a vessel the flow motion cannot handle)
    """
    _refuse(vessel, flow)
    if isinstance(vessel, StraightVessel):
        if not math.isclose(flow.radius, vessel.radius):
            raise ValueError(f"flow_segments: the tube flow's radius {flow.radius} is not the vessel's {vessel.radius}")
        ends = np.array([[[0.0, 0.0, 0.0], [0.0, 0.0, vessel.length]]])
        radius = np.array([[vessel.radius, vessel.radius]])
        return _segments(
            ends,
            radius,
            np.zeros(1, np.int64),
            np.array([[0, 1]]),
            np.array([flow.mean_speed * math.pi * vessel.radius**2]),
            [0],
            [1],
        )
    return _segments(
        np.asarray(vessel.pieces, float),
        np.asarray(vessel.piece_radius, float),
        np.asarray(vessel.piece_edge, np.int64),
        np.asarray(vessel.edges, np.int64),
        np.asarray(flow.edge_flow, float),
        vessel.inlets.tolist(),
        vessel.outlets.tolist(),
    )


def _segments(ends, radius, piece_edge, edges, edge_flow, inlets, outlets) -> FlowSegments:
    n_nodes = int(edges.max()) + 1
    n = len(ends)
    table = np.zeros((n, _WIDTH))
    length = np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1)
    table[:, _A : _A + 3] = ends[:, 0]
    table[:, _E : _E + 3] = (ends[:, 1] - ends[:, 0]) / length[:, None]
    table[:, _LEN], table[:, _R0], table[:, _R1] = length, radius[:, 0], radius[:, 1]
    table[:, _Q], table[:, _EDGE] = edge_flow[piece_edge], piece_edge
    table[:, _PREV : _NODE_B + 1] = -1
    first, last, edge_length = {}, {}, np.zeros(len(edges))
    for p, e in enumerate(piece_edge):
        first.setdefault(int(e), p)
        if int(e) in last:
            table[p, _PREV], table[last[int(e)], _NEXT] = last[int(e)], p
        table[p, _BASE] = edge_length[e]  # arc length of the edge before the piece, for now
        edge_length[e] += length[p]
        last[int(e)] = p
    for e, (i, j) in enumerate(edges):
        table[first[e], _NODE_A], table[last[e], _NODE_B] = i, j
    distance = _flow_distance(n_nodes, edges, edge_flow, edge_length, inlets)
    for p, e in enumerate(piece_edge):
        i, j = edges[e]
        if edge_flow[e] >= 0:
            table[p, _BASE] = distance[i] + table[p, _BASE]
        else:
            table[p, _BASE] = distance[j] + table[p, _BASE] + length[p]
    outs = [[] for _ in range(n_nodes)]
    for e, (i, j) in enumerate(edges):
        if edge_flow[e] > 0:
            outs[i].append((first[e], 1, edge_flow[e]))
        elif edge_flow[e] < 0:
            outs[j].append((last[e], -1, -edge_flow[e]))
    out_start = np.cumsum([0] + [len(o) for o in outs]).astype(np.int64)
    flat = [x for o in outs for x in o]
    out_piece = np.array([x[0] for x in flat], np.int64)
    out_dir = np.array([x[1] for x in flat], np.int64)
    out_weight = np.array([x[2] for x in flat], float)
    outlet = np.zeros(n_nodes, np.bool_)
    outlet[list(outlets)] = True
    ins = [x for i in inlets for x in outs[i]]
    junction = np.bincount(edges.ravel(), minlength=n_nodes) >= 2
    return FlowSegments(
        table,
        out_start,
        out_piece,
        out_dir,
        out_weight,
        outlet,
        np.array([x[0] for x in ins], np.int64),
        np.array([x[1] for x in ins], np.int64),
        np.array([x[2] for x in ins], float),
        junction,
    )


def _flow_distance(n_nodes, edges, edge_flow, edge_length, inlets) -> np.ndarray:
    """Each node's shortest distance (a) from an inlet along edges in their flow direction
    (Dijkstra; 0 where none reaches): the downstream order's key."""
    follow = [[] for _ in range(n_nodes)]
    for e, (i, j) in enumerate(edges):
        if edge_flow[e] > 0:
            follow[i].append((j, edge_length[e]))
        elif edge_flow[e] < 0:
            follow[j].append((i, edge_length[e]))
    dist = np.full(n_nodes, np.inf)
    heap = [(0.0, int(i)) for i in inlets]
    for _, i in heap:
        dist[i] = 0.0
    while heap:
        d, i = heapq.heappop(heap)
        if d > dist[i]:
            continue
        for j, w in follow[i]:
            if d + w < dist[j]:
                dist[j] = d + w
                heapq.heappush(heap, (d + w, j))
    return np.where(np.isfinite(dist), dist, 0.0)


# --- kernels ------------------------------------------------------------------------------------


@njit(cache=True)
def _radius_at(pt, p, s):
    t = min(1.0, max(0.0, s / pt[p, _LEN]))
    return pt[p, _R0] + t * (pt[p, _R1] - pt[p, _R0])


@njit(cache=True)
def _speed(pt, p, s, ox, oy, oz):
    """The Poiseuille profile of piece ``p`` at ``(s, o)``, signed along its axis (a/tau)."""
    radius = _radius_at(pt, p, s)
    r2 = (ox * ox + oy * oy + oz * oz) / (radius * radius)
    if r2 >= 1.0:
        return 0.0
    return 2.0 * pt[p, _Q] / (math.pi * radius * radius) * (1.0 - r2)


@njit(cache=True)
def _turn(ax, ay, az, bx, by, bz, ox, oy, oz):
    """``o`` turned by the smallest rotation taking the unit ``a`` into the unit ``b``, then made
    perpendicular to ``b``."""
    vx, vy, vz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    c = ax * bx + ay * by + az * bz
    if c > -0.999:
        k = (vx * ox + vy * oy + vz * oz) / (1.0 + c)
        ox, oy, oz = (
            ox * c + (vy * oz - vz * oy) + vx * k,
            oy * c + (vz * ox - vx * oz) + vy * k,
            oz * c + (vx * oy - vy * ox) + vz * k,
        )
    h = ox * bx + oy * by + oz * bz
    return ox - h * bx, oy - h * by, oz - h * bz


@njit(cache=True)
def _axial_reach(rho, half, n, pt, p, pad):
    """How far (a) a cylinder of radius ``rho``, half-height ``half`` and axis ``n`` reaches along
    piece ``p``'s axis, plus ``pad``."""
    c = abs(n[0] * pt[p, _E] + n[1] * pt[p, _E + 1] + n[2] * pt[p, _E + 2])
    return rho * math.sqrt(max(0.0, 1.0 - c * c)) + half * c + pad


@njit(cache=True)
def _radial_reach(ex, ey, ez, n, rho, half, ox, oy, oz):
    """How far (a) from the axis of a piece (unit axis ``e``) the bounding cylinder (radius ``rho``,
    half-height ``half``, unit axis ``n``) centred at offset ``o`` from it reaches: the largest
    distance of its two rims, each projected across the axis into an ellipse (semi-axes ``rho |n.e|``
    and ``rho``), sampled at ``_RIM_SAMPLES`` points and raised by the sampling's bound."""
    nx, ny, nz = n[0], n[1], n[2]
    c = nx * ex + ny * ey + nz * ez
    px, py, pz = nx - c * ex, ny - c * ey, nz - c * ez  # the axis' part across the piece
    tilt = math.sqrt(px * px + py * py + pz * pz)
    if tilt > 1e-9:
        ux, uy, uz = px / tilt, py / tilt, pz / tilt
    elif abs(ex) < 0.9:
        ux, uy, uz = 0.0, -ez, ey
        norm = math.sqrt(uy * uy + uz * uz)
        ux, uy, uz = 0.0, uy / norm, uz / norm
    else:
        norm = math.sqrt(ez * ez + ex * ex)
        ux, uy, uz = ez / norm, 0.0, -ex / norm
    vx, vy, vz = ey * uz - ez * uy, ez * ux - ex * uz, ex * uy - ey * ux
    best = 0.0
    for face in (-half, half):
        wx, wy, wz = ox + face * px, oy + face * py, oz + face * pz
        for i in range(_RIM_SAMPLES):
            psi = 2.0 * math.pi * i / _RIM_SAMPLES
            a, b = rho * abs(c) * math.cos(psi), rho * math.sin(psi)
            x, y, z = wx + a * ux + b * vx, wy + a * uy + b * vy, wz + a * uz + b * vz
            best = max(best, x * x + y * y + z * z)
    # the distance is within 2 rho (pi / K)^2 of its sampled maximum (its curvature near the top)
    return math.sqrt(best) + 2.0 * rho * (math.pi / _RIM_SAMPLES) ** 2


@njit(cache=True)
def _into_room(pt, p, s, ox, oy, oz, rho, half, n, pad):
    """The offset ``o`` at ``s`` in piece ``p`` brought towards the axis just enough for the RBC's
    bounding cylinder to lie in the piece's tube (its radius over the cylinder's axial reach, less
    ``pad``): ``(fits, ox, oy, oz)``, ``o`` unchanged where it fits; ``fits`` is False where the
    cylinder does not fit on the axis either (``o`` is then unchanged)."""
    ex, ey, ez = pt[p, _E], pt[p, _E + 1], pt[p, _E + 2]
    ax = _axial_reach(rho, half, n, pt, p, 0.0)
    room = min(_radius_at(pt, p, s - ax), _radius_at(pt, p, s + ax)) - pad
    if _radial_reach(ex, ey, ez, n, rho, half, ox, oy, oz) <= room:
        return True, ox, oy, oz
    if _radial_reach(ex, ey, ez, n, rho, half, 0.0, 0.0, 0.0) > room:
        return False, ox, oy, oz
    lo, hi = 0.0, 1.0
    for _ in range(20):  # the reach is convex in the scale of o: bisection
        mid = 0.5 * (lo + hi)
        if _radial_reach(ex, ey, ez, n, rho, half, mid * ox, mid * oy, mid * oz) <= room:
            lo = mid
        else:
            hi = mid
    return True, lo * ox, lo * oy, lo * oz


@njit(cache=True)
def _towards_room(pt, p, s, ox, oy, oz, rho, half, n, pad, most):
    """The offset ``o`` moved towards the axis of piece ``p`` as :func:`_into_room` brings it into
    the room, but by at most ``most`` (a): ``(ox, oy, oz)`` (unchanged where the RBC does not fit on
    the axis either)."""
    fits, rx, ry, rz = _into_room(pt, p, s, ox, oy, oz, rho, half, n, pad)
    dx, dy, dz = rx - ox, ry - oy, rz - oz
    gap = math.sqrt(dx * dx + dy * dy + dz * dz)
    if not fits or gap <= most:
        return rx, ry, rz
    f = most / gap
    return ox + f * dx, oy + f * dy, oz + f * dz


@njit(cache=True)
def _walk(pt, outlet, p, s, ox, oy, oz, ds, rho, half, axis, end_pad, room_pad):
    """Move ``ds`` (a, signed along the piece's axis) from ``(p, s, o)`` along the pieces of one
    edge: ``(outcome, p, s, ox, oy, oz, node, rest)``. The walk stops at a node (a junction or
    a dead end) with the ``rest`` of the move still to make, or before an outlet's end plane: the
    RBC's cylinder (``rho``, ``half``, ``axis``) must keep ``end_pad`` from it. Past a vertex the
    offset is brought into the next piece's room (:func:`_into_room`, ``room_pad``)."""
    while True:
        length = pt[p, _LEN]
        s_new = s + ds
        forward = ds > 0.0
        node = int(pt[p, _NODE_B] if forward else pt[p, _NODE_A])
        if node >= 0 and outlet[node]:
            reach = _axial_reach(rho, half, axis, pt, p, end_pad)
            beyond = s_new - (length - reach) if forward else reach - s_new
            if beyond > 0.0:
                return _EXIT, p, s, ox, oy, oz, node, beyond
        else:
            beyond = s_new - length if forward else -s_new
        if beyond <= 0.0 or (node >= 0 and outlet[node]):
            scale = _radius_at(pt, p, s_new) / _radius_at(pt, p, s)
            return _INSIDE, p, s_new, ox * scale, oy * scale, oz * scale, -1, 0.0
        if node >= 0:
            return _JUNCTION, p, s, ox, oy, oz, node, beyond
        q = int(pt[p, _NEXT] if forward else pt[p, _PREV])
        scale = (pt[q, _R0] if forward else pt[q, _R1]) / (pt[p, _R1] if forward else pt[p, _R0])
        ox, oy, oz = _turn(pt[p, _E], pt[p, _E + 1], pt[p, _E + 2], pt[q, _E], pt[q, _E + 1], pt[q, _E + 2], ox, oy, oz)
        ox, oy, oz = ox * scale, oy * scale, oz * scale
        p, s, ds = q, (0.0 if forward else pt[q, _LEN]), (beyond if forward else -beyond)
        fits, rx, ry, rz = _into_room(pt, p, s, ox, oy, oz, rho, half, axis, room_pad)
        if fits:
            ox, oy, oz = rx, ry, rz


@njit(cache=True)
def _uniform():
    """A uniform number in [0, 1) from numba's generator, which :func:`_sweep` seeds from the
    simulator's ``numpy.random.Generator`` every step (so runs repeat bit for bit)."""
    return np.random.random()  # noqa: NPY002  (numba's generator: no Generator objects in kernels)


@njit(cache=True)
def _pick(weights, lo, hi):
    """An index in ``[lo, hi)`` drawn with probability proportional to ``weights``."""
    total = 0.0
    for k in range(lo, hi):
        total += weights[k]
    u = _uniform() * total
    for k in range(lo, hi):
        u -= weights[k]
        if u < 0.0:
            return k
    return hi - 1


@njit(cache=True)
def _pick_entry(pt, out_piece, out_dir, out_weight, lo, hi, rho, half, axis, pad):
    """A way out of a node among ``[lo, hi)``, drawn with probability proportional to its flow
    among those whose tube holds the RBC's bounding cylinder on its axis (:func:`_into_room`);
    -1 if none does."""
    total = 0.0
    for k in range(lo, hi):
        q = out_piece[k]
        if _into_room(pt, q, 0.0 if out_dir[k] > 0 else pt[q, _LEN], 0.0, 0.0, 0.0, rho, half, axis, pad)[0]:
            total += out_weight[k]
    if total <= 0.0:
        return -1
    u = _uniform() * total
    last = -1
    for k in range(lo, hi):
        q = out_piece[k]
        if _into_room(pt, q, 0.0 if out_dir[k] > 0 else pt[q, _LEN], 0.0, 0.0, 0.0, rho, half, axis, pad)[0]:
            last = k
            u -= out_weight[k]
            if u < 0.0:
                return k
    return last


@njit(cache=True)
def _random_offset(pt, p, s, margin):
    """A random place of piece ``p``'s cross-section at ``s``, within ``R - margin`` of the axis:
    radius with the flux density ``(1 - r^2/R^2) r``, azimuth uniform."""
    radius = _radius_at(pt, p, s)
    lim = max(0.0, radius - margin) / radius
    x_lim = lim * lim
    f_lim = x_lim - 0.5 * x_lim * x_lim
    x = 1.0 - math.sqrt(max(0.0, 1.0 - 2.0 * _uniform() * f_lim))
    r = radius * math.sqrt(x)
    dx, dy, dz = _random_direction_across(pt, p)
    return r * dx, r * dy, r * dz


@njit(cache=True)
def _random_direction_across(pt, p):
    """A unit vector perpendicular to piece ``p``'s axis, its azimuth uniform."""
    return _random_direction_across_axis(pt[p, _E], pt[p, _E + 1], pt[p, _E + 2])


@njit(cache=True)
def _random_direction_across_axis(ex, ey, ez):
    """A unit vector perpendicular to the unit ``e``, its azimuth uniform."""
    phi = 2.0 * math.pi * _uniform()
    # a unit vector perpendicular to e, then the third of the frame
    if abs(ex) < 0.9:
        ux, uy, uz = 0.0, -ez, ey
    else:
        ux, uy, uz = ez, 0.0, -ex
    norm = math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / norm, uy / norm, uz / norm
    vx, vy, vz = ey * uz - ez * uy, ez * ux - ex * uz, ex * uy - ey * ux
    c, sn = math.cos(phi), math.sin(phi)
    return c * ux + sn * vx, c * uy + sn * vy, c * uz + sn * vz


@njit(cache=True)
def _near_junction(pt, junction, p, s, bound):
    """Whether an RBC at ``s`` on piece ``p`` (bounding radius ``bound``) is within ``bound`` plus
    the piece's radius there of a junction node at either end of the piece."""
    node = int(pt[p, _NODE_A])
    if node >= 0 and junction[node] and s < bound + pt[p, _R0]:
        return True
    node = int(pt[p, _NODE_B])
    return node >= 0 and junction[node] and pt[p, _LEN] - s < bound + pt[p, _R1]


@njit(cache=True)
def _slip(pt, p, ox, oy, oz, move, slip):
    """A relief move: ``move`` (a, signed along piece ``p``'s axis) turned in a random direction
    within ``slip`` (radians) of the streamline, uniform over that cone's solid angle: the offset
    moved across the axis by its lateral part, and the axial part, ``(ox, oy, oz, axial)``."""
    c = 1.0 - _uniform() * (1.0 - math.cos(slip))
    lateral = abs(move) * math.sqrt(max(0.0, 1.0 - c * c))
    dx, dy, dz = _random_direction_across(pt, p)
    return ox + lateral * dx, oy + lateral * dy, oz + lateral * dz, move * c


@njit(cache=True)
def _tilt(n, tilt, out):
    """The unit axis ``n`` turned by an angle drawn uniformly in ``[0, tilt]`` (radians) about a
    random axis perpendicular to it, into ``out``."""
    gx, gy, gz = _random_direction_across_axis(n[0], n[1], n[2])
    angle = tilt * _uniform()
    c, s = math.cos(angle), math.sin(angle)
    x, y, z = c * n[0] + s * gx, c * n[1] + s * gy, c * n[2] + s * gz
    norm = math.sqrt(x * x + y * y + z * z)
    out[0], out[1], out[2] = x / norm, y / norm, z / norm


@njit(cache=True)
def _cylinders_apart(ca, na, rho_a, h_a, cb, nb, rho_b, h_b):
    """Sufficient test that two cylinders (centre, unit axis, radius, half-height) are disjoint:
    a separating axis among the centre line, both axes and their cross product."""
    dx, dy, dz = cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]
    cx, cy, cz = na[1] * nb[2] - na[2] * nb[1], na[2] * nb[0] - na[0] * nb[2], na[0] * nb[1] - na[1] * nb[0]
    axes = ((dx, dy, dz), (na[0], na[1], na[2]), (nb[0], nb[1], nb[2]), (cx, cy, cz))
    for k in range(4):
        ux, uy, uz = axes[k]
        norm = math.sqrt(ux * ux + uy * uy + uz * uz)
        if norm < 1e-9:
            continue
        ux, uy, uz = ux / norm, uy / norm, uz / norm
        pa = abs(na[0] * ux + na[1] * uy + na[2] * uz)
        pb = abs(nb[0] * ux + nb[1] * uy + nb[2] * uz)
        width = h_a * pa + rho_a * math.sqrt(max(0.0, 1.0 - pa * pa)) + h_b * pb + rho_b * math.sqrt(max(0.0, 1.0 - pb * pb))
        if abs(dx * ux + dy * uy + dz * uz) > width:
            return True
    return False


@njit(cache=True)
def _rasters_overlap(cand, rows, k, origin, vox, shape, delta, lo_a, hi_a, lo_b, hi_b):
    """Whether the conservative rasters of ``cand`` (a packed row) and RBC ``k`` share a voxel,
    by the placement grid's arithmetic, in the overlap of their boxes."""
    pad_h = H_PAD_FACTOR * delta
    footprint_box(cand, origin, vox, shape, delta, lo_a, hi_a)
    footprint_box(rows[k : k + 1], origin, vox, shape, delta, lo_b, hi_b)
    for d in range(3):
        lo_a[d] = max(lo_a[d], lo_b[d])
        hi_a[d] = min(hi_a[d], hi_b[d])
        if lo_a[d] > hi_a[d]:
            return False
    for ix in range(lo_a[0], hi_a[0] + 1):
        x = origin[0] + (ix + 0.5) * vox
        for iy in range(lo_a[1], hi_a[1] + 1):
            y = origin[1] + (iy + 0.5) * vox
            for iz in range(lo_a[2], hi_a[2] + 1):
                z = origin[2] + (iz + 0.5) * vox
                if rbc_contains(cand, 0, x, y, z, delta, pad_h) and rbc_contains(rows, k, x, y, z, delta, pad_h):
                    return True
    return False


@njit(cache=True)
def _support(rho, half, cos):
    """Half-width (a) of a cylinder of radius ``rho`` and half-height ``half`` along a unit
    direction at ``cos`` to its axis."""
    return half * abs(cos) + rho * math.sqrt(max(0.0, 1.0 - cos * cos))


@njit(cache=True)
def _in_lumen(cand, rho, half, bound, same_side, kind, vp, slope, wall_pad, delta, vox, origin, shape, lo, hi):
    """Whether the conservative raster of ``cand`` lies in the lumen (and the grid), as the
    placement grid tests it; ``rho``, ``half``: its bounding cylinder, ``bound``: its bounding
    sphere; ``same_side``: in a straight vessel, its ``x, y`` are those of a pose that fitted."""
    cx, cy, cz = cand[0, 0], cand[0, 1], cand[0, 2]
    nx, ny, nz = cand[0, 3], cand[0, 4], cand[0, 5]
    if not lumen_outside(kind, vp, cx, cy, cz, wall_pad + bound * (1.0 + slope), wall_pad + bound):
        return True
    if kind == STRAIGHT and same_side:
        # moved along the axis only: the side wall sees the same raster columns as before
        ez = _support(rho, half, nz)
        if cz - ez >= wall_pad and cz + ez <= vp[1] - wall_pad:
            return True
    if kind == STRAIGHT:
        # |c_xy + v_xy|^2 <= (|c_xy| + support along c_xy)^2 + (support across it)^2 over the cylinder
        radial = math.hypot(cx, cy)
        ux, uy = (cx / radial, cy / radial) if radial > 0.0 else (1.0, 0.0)
        along = _support(rho, half, nx * ux + ny * uy)
        across = _support(rho, half, ny * ux - nx * uy)
        ez = _support(rho, half, nz)
        r_lim = vp[0] - wall_pad
        if (radial + along) ** 2 + across**2 <= r_lim * r_lim and cz - ez >= wall_pad and cz + ez <= vp[1] - wall_pad:
            return True
    elif kind == NETWORK:
        # its bounding box inside one piece shrunk by the padding (a convex set)
        if abs(nx) < 0.9:
            ux, uy, uz = 0.0, -nz, ny
        else:
            ux, uy, uz = nz, 0.0, -nx
        norm = math.sqrt(ux * ux + uy * uy + uz * uz)
        ux, uy, uz = ux / norm, uy / norm, uz / norm
        vx, vy, vz = ny * uz - nz * uy, nz * ux - nx * uz, nx * uy - ny * ux
        for i in range(int(vp[0])):
            o = HEADER + PIECE * i
            holds = True
            for corner in range(8):
                a = rho if corner & 1 else -rho
                b = rho if corner & 2 else -rho
                c = half if corner & 4 else -half
                x = cx + a * ux + b * vx + c * nx
                y = cy + a * uy + b * vy + c * ny
                z = cz + a * uz + b * vz + c * nz
                if not piece_contains(vp, o, x, y, z, wall_pad, wall_pad):
                    holds = False
                    break
            if holds:
                return True
    pad_h = H_PAD_FACTOR * delta
    if not footprint_box(cand, origin, vox, shape, delta, lo, hi):
        return False
    for ix in range(lo[0], hi[0] + 1):
        x = origin[0] + (ix + 0.5) * vox
        for iy in range(lo[1], hi[1] + 1):
            y = origin[1] + (iy + 0.5) * vox
            for iz in range(lo[2], hi[2] + 1):
                z = origin[2] + (iz + 0.5) * vox
                if rbc_contains(cand, 0, x, y, z, delta, pad_h) and lumen_outside(kind, vp, x, y, z, wall_pad, wall_pad):
                    return False
    return True


@njit(cache=True)
def _hash_cell(horigin, hcell, hdims, x, y, z):
    ix = min(hdims[0] - 1, max(0, int((x - horigin[0]) / hcell)))
    iy = min(hdims[1] - 1, max(0, int((y - horigin[1]) / hcell)))
    iz = min(hdims[2] - 1, max(0, int((z - horigin[2]) / hcell)))
    return (ix * hdims[1] + iy) * hdims[2] + iz


@njit(cache=True)
def _link(head, nxt, prv, cell_of, j, c):
    prv[j] = -1
    nxt[j] = head[c]
    if head[c] >= 0:
        prv[head[c]] = j
    head[c] = j
    cell_of[j] = c


@njit(cache=True)
def _unlink(head, nxt, prv, cell_of, j):
    c = cell_of[j]
    if prv[j] >= 0:
        nxt[prv[j]] = nxt[j]
    else:
        head[c] = nxt[j]
    if nxt[j] >= 0:
        prv[nxt[j]] = prv[j]


@njit(cache=True)
def _fits(j, cand, rows, cyl, robots, geometry, grid, hashing, absent, buf, hit):
    """Whether RBC ``j`` may take the pose ``cand`` (module doc: no robot centre in its padded
    shape, its raster in the lumen and apart from every other RBC's, those ``absent`` left out):
    ``_FITS``, or what stops it, ``_ROBOT``, ``_WALL`` or ``_RBC`` (that RBC in ``hit[0]``)."""
    rho, half, bound, robot_bound = cyl
    kind, vp, slope, wall_pad = geometry
    origin, vox, shape, delta = grid
    horigin, hcell, hdims, head, nxt = hashing
    cx, cy, cz = cand[0, 0], cand[0, 1], cand[0, 2]
    for r in range(robots.shape[0]):
        dx, dy, dz = robots[r, 0] - cx, robots[r, 1] - cy, robots[r, 2] - cz
        if dx * dx + dy * dy + dz * dz < robot_bound[j] ** 2 and rbc_contains(
            cand, 0, robots[r, 0], robots[r, 1], robots[r, 2], ROBOT_RADIUS, ROBOT_RADIUS
        ):
            return _ROBOT
    same_side = cand[0, 0] == rows[j, 0] and cand[0, 1] == rows[j, 1]
    if not _in_lumen(
        cand, rho[j], half[j], bound[j], same_side, kind, vp, slope, wall_pad, delta, vox, origin, shape, buf[0], buf[1]
    ):
        return _WALL
    ix = min(hdims[0] - 1, max(0, int((cx - horigin[0]) / hcell)))
    iy = min(hdims[1] - 1, max(0, int((cy - horigin[1]) / hcell)))
    iz = min(hdims[2] - 1, max(0, int((cz - horigin[2]) / hcell)))
    for ax in range(max(0, ix - 1), min(hdims[0], ix + 2)):
        for ay in range(max(0, iy - 1), min(hdims[1], iy + 2)):
            for az in range(max(0, iz - 1), min(hdims[2], iz + 2)):
                k = head[(ax * hdims[1] + ay) * hdims[2] + az]
                while k >= 0:
                    if k != j and not absent[k]:
                        dx, dy, dz = rows[k, 0] - cx, rows[k, 1] - cy, rows[k, 2] - cz
                        reach = bound[j] + bound[k]
                        if dx * dx + dy * dy + dz * dz < reach * reach and not _cylinders_apart(
                            cand[0, :3], cand[0, 3:6], rho[j], half[j], rows[k, :3], rows[k, 3:6], rho[k], half[k]
                        ):
                            if _rasters_overlap(cand, rows, k, origin, vox, shape, delta, buf[0], buf[1], buf[2], buf[3]):
                                hit[0] = k
                                return _RBC
                    k = nxt[k]
    return _FITS


@njit(cache=True)
def _across(pt, p, q, into, ox, oy, oz, rest):
    """The centre at offset ``o`` in the end plane of piece ``p`` (its downstream end) carried on
    by ``rest`` (a) along the flow in piece ``q`` (entered along ``into``: +1 along its axis from
    its start, -1 against it from its end), without a jump: ``(s, ox, oy, oz)`` in ``q``'s
    coordinates (``s`` may lie a little outside ``[0, L]`` beside the node)."""
    end = pt[p, _LEN] if pt[p, _Q] >= 0.0 else 0.0
    x = pt[p, _A] + end * pt[p, _E] + ox + rest * into * pt[q, _E] - pt[q, _A]
    y = pt[p, _A + 1] + end * pt[p, _E + 1] + oy + rest * into * pt[q, _E + 1] - pt[q, _A + 1]
    z = pt[p, _A + 2] + end * pt[p, _E + 2] + oz + rest * into * pt[q, _E + 2] - pt[q, _A + 2]
    s = x * pt[q, _E] + y * pt[q, _E + 1] + z * pt[q, _E + 2]
    return s, x - s * pt[q, _E], y - s * pt[q, _E + 1], z - s * pt[q, _E + 2]


@njit(cache=True)
def _attempt(
    j,
    relief,
    rows,
    anchors,
    piece,
    s,
    off,
    chosen,
    cyl,
    segments,
    robots,
    geometry,
    grid,
    hashing,
    steps,
    lift,
    slip,
    tilt,
    tries,
    steer,
    absent,
    cand,
    axis,
    buf,
    hit,
):
    """RBC ``j``'s moves tried in turn (module doc): the plain ones (the move, shortened, lifted) or,
    with ``relief``, the relief moves near a junction. Returns ``(fitted, outcome, p, s, ox, oy, oz,
    blocker)``: the first pose that fits, its centre and axis in ``cand``; ``blocker``: the RBC that
    stopped the full move (or its first place past a node), -1 if none did."""
    pt, out_start, out_piece, out_dir, out_weight, outlet, in_piece, in_dir, in_weight = segments[:9]
    rho, half = cyl[0], cyl[1]
    wall_pad = geometry[3]
    vox = grid[1]
    room_pad = wall_pad + grid[3]  # the lattice moves a centre by up to delta
    w = _speed(pt, piece[j], s[j], off[j, 0], off[j, 1], off[j, 2])
    cand[0, 3:] = rows[j, 3:]
    dx, dy, dz, target = _lane(j, rows, piece, s, chosen, cyl, segments, room_pad)
    near = _near_junction(pt, segments[9], piece[j], s[j], cyl[2][j])
    ns = steps.shape[0]
    walled = False
    blocker = -1
    first, last = (2 * ns + 1, 2 * ns + 1 + tries) if relief else (0, 2 * ns + 1)
    steered = (target > 0.0 or near) and not relief  # the full move steered first, then the moves as they are
    for g in range(first - steered, last):
        f = max(g, first)
        ox, oy, oz = off[j, 0], off[j, 1], off[j, 2]
        axis[:] = rows[j, 3:6]
        move = w * steps[f % ns] if f < 2 * ns else w * steps[0]
        if ns <= f <= 2 * ns:
            if not walled:
                continue
            r = math.sqrt(ox * ox + oy * oy + oz * oz)
            lifted = max(0.0, r - lift) / r if r > 0.0 else 0.0
            ox, oy, oz = ox * lifted, oy * lifted, oz * lifted
        if g < first and near:  # converging into the room after a junction, off the streamline by up to steer
            ox, oy, oz = _towards_room(pt, piece[j], s[j], ox, oy, oz, rho[j], half[j], axis, room_pad, abs(move) * steer)
        if g < first and target > 0.0:  # towards the side of the daughter drawn, off the streamline by up to steer
            across = ox * dx + oy * dy + oz * dz
            if across < target:
                lateral = min(target - across, abs(move) * steer)
                ox, oy, oz = ox + lateral * dx, oy + lateral * dy, oz + lateral * dz
                fits, ox, oy, oz = _into_room(pt, piece[j], s[j], ox, oy, oz, rho[j], half[j], axis, room_pad)
        if f > 2 * ns:  # the relief: the move turned off the streamline, later ones anywhere; a tilt
            cone = slip if f - 2 * ns <= (tries + 1) // 2 else math.pi
            ox, oy, oz, move = _slip(pt, piece[j], ox, oy, oz, move, cone)
            _tilt(rows[j, 3:6], tilt, axis)
            fits, ox, oy, oz = _into_room(pt, piece[j], s[j], ox, oy, oz, rho[j], half[j], axis, room_pad)
        if f == 2 * ns:  # the lift alone
            outcome, p, sp, node, rest = _INSIDE, piece[j], s[j], -1, 0.0
        else:
            outcome, p, sp, ox, oy, oz, node, rest = _walk(
                pt, outlet, piece[j], s[j], ox, oy, oz, move, rho[j], half[j], axis, wall_pad + vox, room_pad
            )
            if outcome != _INSIDE and move * w < 0.0:
                continue  # a relief move back upstream stays on its edge
        fresh = 0  # the first place tried that is drawn at random
        places = 1
        if outcome == _JUNCTION:
            lo, hi = out_start[node], out_start[node + 1]
            if chosen[j] < lo or chosen[j] >= hi:
                chosen[j] = _pick_entry(pt, out_piece, out_dir, out_weight, lo, hi, rho[j], half[j], axis, room_pad)
            if chosen[j] < 0:
                break  # a dead end, or no way out that the RBC fits: wait
            k = _its_side(pt, out_piece, out_dir, lo, hi, chosen[j], p, ox, oy, oz, rho[j], half[j], axis, room_pad)
            q = out_piece[k]
            sp, ox, oy, oz = _across(pt, p, q, out_dir[k], ox, oy, oz, min(rest, 0.5 * pt[q, _LEN]))
            ox, oy, oz = _towards_room(pt, q, sp, ox, oy, oz, rho[j], half[j], axis, room_pad, abs(move) * steer)
            p = q
            fresh, places = 1, 1 + tries
        elif outcome == _EXIT:
            if in_piece.shape[0] == 0:
                break
            k = _pick(in_weight, 0, in_piece.shape[0])
            q = in_piece[k]
            entry = min(_axial_reach(rho[j], half[j], axis, pt, q, wall_pad + vox) + rest, 0.5 * pt[q, _LEN])
            p, sp = q, (entry if in_dir[k] > 0 else pt[q, _LEN] - entry)
            places = tries
        for t in range(places):
            if t >= fresh and outcome != _INSIDE:
                ox, oy, oz = _random_offset(pt, p, sp, wall_pad + half[j])
            if outcome != _INSIDE and t >= fresh:
                fits, ox, oy, oz = _into_room(pt, p, sp, ox, oy, oz, rho[j], half[j], axis, room_pad)
                if not fits:
                    continue
            cand[0, 3:6] = axis
            cand[0, 0] = pt[p, _A] + sp * pt[p, _E] + ox
            cand[0, 1] = pt[p, _A + 1] + sp * pt[p, _E + 1] + oy
            cand[0, 2] = pt[p, _A + 2] + sp * pt[p, _E + 2] + oz
            for d in range(3):  # onto the RBC's lattice: its raster is its placed one shifted
                cand[0, d] = anchors[j, d] + vox * round((cand[0, d] - anchors[j, d]) / vox)
            met = _fits(j, cand, rows, cyl, robots, geometry, grid, hashing, absent, buf, hit)
            if met == _FITS:
                return True, outcome, p, sp, ox, oy, oz, blocker
            if g == 0 and t == 0:
                walled = met == _WALL
                if met == _RBC:
                    blocker = hit[0]
    return False, _INSIDE, piece[j], s[j], off[j, 0], off[j, 1], off[j, 2], blocker


@njit(cache=True)
def _across_towards(pt, p, q, into):
    """The unit direction across piece ``p`` (perpendicular to its axis) in which the flow turns
    into piece ``q`` (entered along ``into``) at the node where ``p``'s flow ends: ``(dx, dy, dz)``,
    zero where ``q`` goes straight on."""
    sign = 1.0 if pt[p, _Q] >= 0.0 else -1.0
    ex, ey, ez = sign * pt[p, _E], sign * pt[p, _E + 1], sign * pt[p, _E + 2]
    ux, uy, uz = into * pt[q, _E], into * pt[q, _E + 1], into * pt[q, _E + 2]
    c = ux * ex + uy * ey + uz * ez
    dx, dy, dz = ux - c * ex, uy - c * ey, uz - c * ez
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    if norm < 1e-6:
        return 0.0, 0.0, 0.0
    return dx / norm, dy / norm, dz / norm


@njit(cache=True)
def _lane(j, rows, piece, s, chosen, cyl, segments, room_pad):
    """Where RBC ``j`` steers on the last piece before a junction (module doc): the unit direction
    across its piece towards the daughter drawn for it (drawn here if not yet, as at the node) and
    how far off the axis its centre aims that way, its bounding cylinder's half-width along it:
    ``(dx, dy, dz, target)``, ``target`` 0 where it does not steer."""
    pt, out_start, out_piece, out_dir, out_weight, junction = (
        segments[0],
        segments[1],
        segments[2],
        segments[3],
        segments[4],
        segments[9],
    )
    p = piece[j]
    node = int(pt[p, _NODE_B] if pt[p, _Q] >= 0.0 else pt[p, _NODE_A])
    if node < 0 or not junction[node] or out_start[node + 1] == out_start[node]:
        return 0.0, 0.0, 0.0, 0.0
    lo, hi = out_start[node], out_start[node + 1]
    if chosen[j] < lo or chosen[j] >= hi:
        chosen[j] = _pick_entry(pt, out_piece, out_dir, out_weight, lo, hi, cyl[0][j], cyl[1][j], rows[j, 3:6], room_pad)
    if chosen[j] < 0:
        return 0.0, 0.0, 0.0, 0.0
    dx, dy, dz = _across_towards(pt, p, out_piece[chosen[j]], out_dir[chosen[j]])
    n = rows[j, 3:6]
    return dx, dy, dz, _support(cyl[0][j], cyl[1][j], n[0] * dx + n[1] * dy + n[2] * dz)


@njit(cache=True)
def _its_side(pt, out_piece, out_dir, lo, hi, k, p, ox, oy, oz, rho, half, axis, pad):
    """The daughter an RBC at offset ``o`` in the end plane of piece ``p`` crosses into, ``k``
    drawn for it: ``k`` unless the RBC is on the far side of the parent's axis from it (``o``
    against the direction the flow turns into it), then the daughter that turns most towards
    ``o`` among those whose tube holds the RBC on its axis."""
    dx, dy, dz = _across_towards(pt, p, out_piece[k], out_dir[k])
    if ox * dx + oy * dy + oz * dz >= 0.0:
        return k
    best, side = k, 0.0
    for i in range(lo, hi):
        q = out_piece[i]
        dx, dy, dz = _across_towards(pt, p, q, out_dir[i])
        toward = ox * dx + oy * dy + oz * dz
        if toward > side and _into_room(pt, q, 0.0 if out_dir[i] > 0 else pt[q, _LEN], 0.0, 0.0, 0.0, rho, half, axis, pad)[0]:
            best, side = i, toward
    return best


@njit(cache=True)
def _place(j, pose, p, sp, ox, oy, oz, rows, piece, s, off, hashing, links):
    """Put RBC ``j`` at ``pose`` (its centre and axis) on piece ``p`` at ``(sp, o)``, the hash of
    centres kept up to date."""
    horigin, hcell, hdims, head, nxt = hashing
    prv, cell_of = links
    rows[j, :6] = pose[:6]
    piece[j], s[j] = p, sp
    off[j, 0], off[j, 1], off[j, 2] = ox, oy, oz
    c = _hash_cell(horigin, hcell, hdims, pose[0], pose[1], pose[2])
    if c != cell_of[j]:
        _unlink(head, nxt, prv, cell_of, j)
        _link(head, nxt, prv, cell_of, j, c)


@njit(cache=True)
def _sweep(
    rows,
    anchors,
    piece,
    s,
    off,
    chosen,
    cyl,
    segments,
    robots,
    geometry,
    grid,
    hashing,
    links,
    steps,
    lift,
    slip,
    tilt,
    tries,
    steer,
    train,
    seed,
    tally,
):
    """One control step of advection for every RBC (module doc); returns how many moved.

    ``steps``: the moves tried in turn as fractions of the flow's, times ``t_c`` (tau), then again
    lifted by ``lift`` (a) towards the axis if the full move met the wall; ``tries``: random
    places tried at an inlet or a full junction, and relief moves near a junction; ``slip``: the
    relief cone's half-angle (radians); ``train``: the most RBCs that move together as a train;
    ``tally``: ``[re-entries, waits, entries into each edge at its upstream node ...]``."""
    np.random.seed(seed)  # noqa: NPY002  (numba's generator, see _uniform)
    pt, junction = segments[0], segments[9]
    m = rows.shape[0]
    key = np.empty(m)
    for j in range(m):
        key[j] = pt[piece[j], _BASE] + (s[j] if pt[piece[j], _Q] >= 0.0 else -s[j])
    order = np.argsort(-key)
    cand = np.empty((1, 7))
    axis = np.empty(3)
    buf = np.empty((4, 3), np.int64)
    hit = np.empty(1, np.int64)
    absent = np.zeros(m, np.bool_)
    done = np.zeros(m, np.bool_)  # moved this step
    cars = np.empty(train, np.int64)  # a train's RBCs, in the order they moved
    how = np.empty(train, np.int64)  # and how each moved (_INSIDE, _JUNCTION, _EXIT)
    was = np.empty((train, 11))  # and where each was: pose, piece, s, offset
    moved = 0
    for n in range(m):
        j = order[n]
        if done[j] or _speed(pt, piece[j], s[j], off[j, 0], off[j, 1], off[j, 2]) == 0.0:
            continue
        args = (
            rows,
            anchors,
            piece,
            s,
            off,
            chosen,
            cyl,
            segments,
            robots,
            geometry,
            grid,
            hashing,
            steps,
            lift,
            slip,
            tilt,
            tries,
            steer,
        )
        fitted, outcome, p, sp, ox, oy, oz, lead = _attempt(j, False, *args, absent, cand, axis, buf, hit)
        if fitted:
            _place(j, cand[0], p, sp, ox, oy, oz, rows, piece, s, off, hashing, links)
            cars[0], how[0] = j, outcome
            size = 1
        else:
            size = _train(j, lead, args, absent, done, cand, axis, buf, hit, cars, how, was, links)
        if size == 0 and _near_junction(pt, junction, piece[j], s[j], cyl[2][j]):
            fitted, outcome, p, sp, ox, oy, oz, lead = _attempt(j, True, *args, absent, cand, axis, buf, hit)
            if fitted:
                _place(j, cand[0], p, sp, ox, oy, oz, rows, piece, s, off, hashing, links)
                cars[0], how[0] = j, outcome
                size = 1
        for c in range(size):
            k = cars[c]
            done[k] = True
            if how[c] == _JUNCTION:
                chosen[k] = -1
            elif how[c] == _EXIT:
                tally[0] += 1
            if how[c] != _INSIDE:
                tally[2 + int(pt[piece[k], _EDGE])] += 1
        moved += size
    for j in range(m):
        if not done[j] and _speed(pt, piece[j], s[j], off[j, 0], off[j, 1], off[j, 2]) != 0.0:
            tally[1] += 1
    return moved


@njit(cache=True)
def _train(j, lead, args, absent, done, cand, axis, buf, hit, cars, how, was, links):
    """RBC ``j``, whose moves all failed with ``lead`` in the way of its full move, moves as a train
    with ``lead`` (module doc): each car's move is tried with the car ahead of it absent, then
    that car's own move with the cars behind it at their new places, until the lead's move fits
    (every car then keeps its move: the number of cars), or a car finds no move, the lead is
    blocked by an RBC that has moved this step or a car, or the train is ``len(cars)`` long
    (every car goes back: 0)."""
    rows, piece, s, off, pt, hashing = args[0], args[2], args[3], args[4], args[7][0], args[11]
    size = 0
    car = j
    while lead >= 0 and not done[lead] and size + 1 < cars.shape[0]:
        if _speed(pt, piece[lead], s[lead], off[lead, 0], off[lead, 1], off[lead, 2]) == 0.0:
            break
        absent[lead] = True
        fitted, outcome, p, sp, ox, oy, oz, _ = _attempt(car, False, *args, absent, cand, axis, buf, hit)
        absent[lead] = False
        if not fitted:
            break
        was[size, :6] = rows[car, :6]
        was[size, 6], was[size, 7] = piece[car], s[car]
        was[size, 8:] = off[car]
        cars[size], how[size] = car, outcome
        done[car] = True  # a car: not a lead again
        _place(car, cand[0], p, sp, ox, oy, oz, rows, piece, s, off, hashing, links)
        size += 1
        fitted, outcome, p, sp, ox, oy, oz, ahead = _attempt(lead, False, *args, absent, cand, axis, buf, hit)
        if fitted:
            _place(lead, cand[0], p, sp, ox, oy, oz, rows, piece, s, off, hashing, links)
            cars[size], how[size] = lead, outcome
            for c in range(size):
                done[cars[c]] = False  # the caller marks every car
            return size + 1
        car, lead = lead, ahead
    for c in range(size - 1, -1, -1):  # the train does not move: every car back where it was
        k = cars[c]
        done[k] = False
        _place(k, was[c], int(was[c, 6]), was[c, 7], was[c, 8], was[c, 9], was[c, 10], rows, piece, s, off, hashing, links)
    return 0


# --- the motion ---------------------------------------------------------------------------------


def bounding_cylinder(scales: np.ndarray, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """Radius and half-height (a) of the cylinder about an RBC's axis that holds its conservative
    raster (the RBC padded by ``delta`` on ``rho`` and ``H_PAD_FACTOR delta`` on ``h``)."""
    scales = np.asarray(scales, dtype=np.float64)
    rho = RIM_RADIUS * scales + delta
    return rho, HALF_HEIGHT * scales + (RIM_SLOPE + H_PAD_FACTOR) * delta + 1e-9


class RBCFlowMotion:
    """RBCs carried by the flow along a straight vessel or a network (module doc).

    :param scene: the scene to move (modified in place)
    :param flow: the vessel's Poiseuille flow (:class:`PoiseuilleTube`, :class:`NetworkFlow`)
    :param t_c: control interval (tau): one move per RBC per control step
    :param voxel: edge of the placement's occupancy grid (a), whose rasters define "no overlap"
    :param tries: random places tried at an inlet or a full junction, and relief moves near a
        junction, before the RBC waits
    :raises ConfigError: before any work, without a Poiseuille flow or in another vessel
    """

    #: The fractions of the flow's move tried in turn before an RBC waits.
    SHORTEN = (1.0, 0.5, 0.25)
    #: How far (a) an RBC whose move meets the wall is lifted towards the axis for a second try.
    LIFT = 0.5
    #: Half-angle (degrees) of the cone about the streamline of the relief moves near a junction.
    SLIP_ANGLE = 60.0
    #: Largest turn (degrees) of an RBC's axis in a relief move.
    TILT = 20.0
    #: The most RBCs that move together as a train.
    TRAIN = 4
    #: Largest angle (degrees) off its streamline at which an RBC steers towards its daughter's side.
    STEER = 30.0

    def __init__(self, scene: Scene, flow: VelocityField | None, t_c: float, voxel: float = 0.4, tries: int = 8) -> None:
        self.segments = flow_segments(scene.vessel, flow)
        self.scene = scene
        self.flow = flow
        self.t_c = check_range("RBCFlowMotion: t_c", t_c, 0.0, low_inclusive=False, argument=True)
        self.tries = check_int("RBCFlowMotion: tries", tries, 1, argument=True)
        grid = OccupancyGrid(scene.vessel, voxel)  # only its frame: no voxel is ever stored
        self.voxel, self.delta, self.wall_pad = grid.voxel, grid.delta, grid.wall_pad
        self._grid = (grid.origin, grid.voxel, np.array(grid.occ.shape, np.int64), grid.delta)
        del grid
        vessel = scene.vessel
        self._geometry = (vessel.kind, np.ascontiguousarray(vessel.params, dtype=np.float64), vessel.slope(), self.wall_pad)
        rho, half = bounding_cylinder(scene.scales, self.delta)
        self._cyl = (rho, half, np.hypot(rho, half), np.hypot(*padded_extent(scene.scales, ROBOT_RADIUS)))
        self.rows = np.ascontiguousarray(np.column_stack([scene.centres, scene.axes, scene.scales]), dtype=np.float64)
        self.anchors = self.rows[:, :3].copy()
        self.piece, self.s, self.offset = self._locate(self.rows[:, :3])
        self.chosen = np.full(scene.n_rbc, -1, np.int64)
        self.tally = np.zeros(2 + int(self.segments.pieces[:, _EDGE].max()) + 1, np.int64)
        self._build_hash()

    # --- set-up ---

    def _locate(self, centres: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each RBC's piece (the network's junction rule), axial coordinate and offset."""
        pt = self.segments.pieces
        if len(pt) == 1:
            piece = np.zeros(len(centres), np.int64)
        else:
            piece = self.scene.vessel.locate(centres)[0].astype(np.int64)
            if np.any(piece < 0):
                raise ValueError(f"RBCFlowMotion: RBC {int(np.flatnonzero(piece < 0)[0])} lies outside the lumen")
        rel = centres - pt[piece, _A : _A + 3]
        e = pt[piece, _E : _E + 3]
        s = np.einsum("ij,ij->i", rel, e)
        return piece, s, np.ascontiguousarray(rel - s[:, None] * e)

    def _build_hash(self) -> None:
        low, high = self.scene.vessel.bounds()
        cell = 2.0 * float(self._cyl[2].max(initial=1.0))
        self._horigin = low - cell
        self._hcell = cell
        self._hdims = np.ceil((high - low) / cell).astype(np.int64) + 3
        self._head = np.full(int(np.prod(self._hdims)), -1, np.int64)
        m = self.scene.n_rbc
        self._nxt, self._prv, self._cell_of = np.full(m, -1, np.int64), np.full(m, -1, np.int64), np.zeros(m, np.int64)
        _fill_hash(self.rows, self._horigin, self._hcell, self._hdims, self._head, self._nxt, self._prv, self._cell_of)

    # --- counters ---

    @property
    def reentered(self) -> int:
        """RBCs that left through an outlet and came back at an inlet."""
        return int(self.tally[0])

    @property
    def waited(self) -> int:
        """RBC moves that found no room (the RBC waited a step)."""
        return int(self.tally[1])

    @property
    def entered(self) -> np.ndarray:
        """Per edge, RBCs that entered it at its upstream node: at a junction, or at an inlet
        (re-entering)."""
        return self.tally[2:].copy()

    # --- stepping ---

    def sweep(self, rng: np.random.Generator, robot_positions: np.ndarray) -> int:
        """One control step of advection; returns how many RBCs moved. The scene's grids follow
        (:meth:`Scene.update_moved`)."""
        sc = self.scene
        if sc.n_rbc == 0:
            return 0
        robots = np.ascontiguousarray(np.asarray(robot_positions, dtype=np.float64).reshape(-1, 3))
        moved = _sweep(
            self.rows,
            self.anchors,
            self.piece,
            self.s,
            self.offset,
            self.chosen,
            self._cyl,
            tuple(self.segments),
            robots,
            self._geometry,
            self._grid,
            (self._horigin, self._hcell, self._hdims, self._head, self._nxt),
            (self._prv, self._cell_of),
            np.array(self.SHORTEN) * self.t_c,
            self.LIFT,
            math.radians(self.SLIP_ANGLE),
            math.radians(self.TILT),
            self.tries,
            math.tan(math.radians(self.STEER)),
            self.TRAIN,
            int(rng.integers(0, 2**31 - 1)),
            self.tally,
        )
        if moved:
            sc.centres[:] = self.rows[:, :3]
            sc.axes[:] = self.rows[:, 3:6]
            sc.update_moved()
        return int(moved)


@njit(cache=True)
def _fill_hash(rows, horigin, hcell, hdims, head, nxt, prv, cell_of):
    for j in range(rows.shape[0]):
        _link(head, nxt, prv, cell_of, j, _hash_cell(horigin, hcell, hdims, rows[j, 0], rows[j, 1], rows[j, 2]))
