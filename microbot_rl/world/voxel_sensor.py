"""The robot's local 3D sensor: a binary voxel cube aligned with its frame.

Voxel ``[i, j, k]`` has its centre at ``r + w ((i - c) p + (j - c) q1 + (k - c) q2)`` with
``c = (n - 1) / 2``, ``w`` the voxel width and ``(p, q1, q2)`` the robot's frame
(:func:`microbot_rl.world.robot.steering_frame`): axis 0 looks ahead, axis 1 along ``q1``, axis 2
along ``q2``. A voxel reads 1 when its centre is inside a padded RBC or outside the padded wall,
the same exact test the collision rule uses (no pre-rasterisation, so no disagreement bound).

How a cube is filled (``_sense``). The lattice is affine in ``(i, j, k)``, so the cube is
rasterised object by object instead of point by point through the scene's grids:

- *wall*: in free space no voxel is blocked; in a straight vessel, when the ball of the cube's
  half-diagonal about the robot lies inside the padded lumen with a margin of
  :data:`MARGIN`, none is, else a lattice plane whose four corner voxels lie inside it by the
  margin is free (the lumen is convex) and the other planes' voxels get the wall's exact test
  (:func:`~microbot_rl.world.vessel.lumen_outside`); in a network only the pieces that can
  reach the cube count, and each row of voxels (a line along ``q2``) is cut by their padded
  bounding capsules and end planes by interval arithmetic on the row, the exact test kept for
  the voxels within :data:`ROW_MARGIN` of a bound (``_wall_network``);
  curved vessels answer each voxel through :func:`~microbot_rl.world.scene.blocked_points`;
- *RBCs*: the RBCs are bucketed by centre once per call (cubic buckets of
  :data:`RBC_BUCKET` a; nothing is kept between calls, so RBCs moved in place are sensed where
  they are). For each RBC in a bucket within reach whose padded bounding sphere
  (:func:`~microbot_rl.world.rbc.bounding_radius` plus :data:`MARGIN`) comes within the cube's
  half-diagonal of the robot, the RBC's centre and axis are written in lattice coordinates and
  only the voxels inside the cylinder that holds the padded RBC
  (:func:`~microbot_rl.world.rbc.padded_extent` plus :data:`MARGIN`) get the exact test
  :func:`~microbot_rl.world.rbc.rbc_contains`, or-ed into the cube. Per lattice row the
  cylinder is an interval solved in closed form (a linear slab and a quadratic in the row
  coordinate, ``_row_span``); rows run along the lattice axis that leaves the fewest of
  them (``_rbc_into``).

Every voxel centre is computed with the same floating-point operations as
:meth:`VoxelSensor.voxel_centres` and every reported 1 comes from the exact test at that centre;
the culling only skips voxels that lie farther than :data:`MARGIN` beyond an object's bound, a
margin orders of magnitude above the rounding of the lattice and frame. So the cube equals the
per-point test bit for bit (:meth:`VoxelSensor.sense_points`, kept as the reference; tests
compare both with a brute-force test over all RBCs).

Two presets (both plain configs): the authors' code and supplement, 11^3 voxels of 2.5 a
(range 27.5 a = 13.75 µm); the paper's text, 30^3 voxels of 1 a (range 30 a = 15 µm).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from microbot_rl.errors import check_int, check_range
from microbot_rl.world.rbc import padded_extent, rbc_contains
from microbot_rl.world.robot import frames, steering_frame
from microbot_rl.world.round_cones import piece_contains, piece_count, piece_offset, segment_distance2
from microbot_rl.world.scene import ROBOT_RADIUS, SceneArrays, blocked_points
from microbot_rl.world.vessel import FREE, NETWORK, STRAIGHT, lumen_outside

#: Culling margin (a): a voxel is skipped only if it lies this far beyond an object's bound.
#: Rounding of voxel centres and frames is below 1e-10 a for coordinates up to 1e5 a.
MARGIN = 1e-6
#: Edge (a) of the buckets the RBCs are sorted into by centre, once per ``_sense`` call.
RBC_BUCKET = 16.0
#: Slack (voxels) by which ``_rbc_into`` widens its boxes and row intervals: above their
#: rounding, as :data:`MARGIN` is above the lattice's.
_SLACK = 1e-9
#: Below this, a row's ``h`` or ``rho`` is taken constant along it (``_row_span``).
_FLAT = 1e-24


@njit(cache=True, parallel=True)
def _sense_points(sa: SceneArrays, pos, ori, n, width, out):
    """The per-point path: every voxel centre through :func:`blocked_points` (the reference)."""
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


@njit(cache=True)
def _rbc_buckets(rbcs, cell):
    """RBC indices sorted into cubic buckets of edge ``cell`` by centre: ``(low, dims, start,
    items)``, the RBCs of bucket ``c`` being ``items[start[c]:start[c + 1]]``."""
    m = rbcs.shape[0]
    low = np.zeros(3)
    dims = np.ones(3, np.int64)
    for d in range(3):
        if m:
            low[d], high = rbcs[:, d].min(), rbcs[:, d].max()
            dims[d] = int((high - low[d]) / cell) + 1
    start = np.zeros(dims[0] * dims[1] * dims[2] + 1, np.int64)
    bucket = np.empty(m, np.int64)
    for j in range(m):
        c = 0
        for d in range(3):
            c = c * dims[d] + min(dims[d] - 1, int((rbcs[j, d] - low[d]) / cell))
        bucket[j] = c
        start[c + 1] += 1
    for c in range(start.shape[0] - 1):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    items = np.empty(m, np.int64)
    for j in range(m):
        items[fill[bucket[j]]] = j
        fill[bucket[j]] += 1
    return low, dims, start, items


@njit(cache=True)
def _wall_straight(vp, x0, y0, z0, p, q1, q2, off, plane_j, plane_k, reach, flat):
    """The straight vessel's wall into ``flat``. The padded lumen is convex, so the cube is all
    free when the ball of radius ``reach`` about the robot lies inside it by :data:`MARGIN`, and
    a plane ``i`` of the lattice is when its four corner voxels do; the other planes get every
    voxel's exact test, in one loop over the plane (``plane_j[v], plane_k[v]``: the offsets
    ``off[j], off[k]`` of its voxel ``v = j n + k``)."""
    n = off.shape[0]
    r = vp[0] - ROBOT_RADIUS
    if math.sqrt(x0 * x0 + y0 * y0) + reach + MARGIN < r and z0 - reach - MARGIN > 0.0 and z0 + reach + MARGIN < vp[1]:
        flat[:] = False
        return
    lo, hi = off[0], off[n - 1]
    for i in range(n):
        ax = x0 + off[i] * p[0]
        ay = y0 + off[i] * p[1]
        az = z0 + off[i] * p[2]
        plane = flat[i * n * n : (i + 1) * n * n]
        if (
            _straight_inside(vp, ax + lo * q1[0] + lo * q2[0], ay + lo * q1[1] + lo * q2[1], az + lo * q1[2] + lo * q2[2])
            and _straight_inside(vp, ax + lo * q1[0] + hi * q2[0], ay + lo * q1[1] + hi * q2[1], az + lo * q1[2] + hi * q2[2])
            and _straight_inside(vp, ax + hi * q1[0] + lo * q2[0], ay + hi * q1[1] + lo * q2[1], az + hi * q1[2] + lo * q2[2])
            and _straight_inside(vp, ax + hi * q1[0] + hi * q2[0], ay + hi * q1[1] + hi * q2[1], az + hi * q1[2] + hi * q2[2])
        ):
            plane[:] = False
            continue
        for v in range(n * n):
            plane[v] = lumen_outside(
                STRAIGHT,
                vp,
                ax + plane_j[v] * q1[0] + plane_k[v] * q2[0],
                ay + plane_j[v] * q1[1] + plane_k[v] * q2[1],
                az + plane_j[v] * q1[2] + plane_k[v] * q2[2],
                ROBOT_RADIUS,
                0.0,
            )


@njit(cache=True, _nrt=False)
def _straight_inside(vp, x, y, z):
    """Is the point inside the straight vessel's padded lumen by :data:`MARGIN`?"""
    return not lumen_outside(STRAIGHT, vp, x, y, z, ROBOT_RADIUS + MARGIN, MARGIN)


@njit(cache=True, _nrt=False)
def _plane_depth(vp, o, x, y, z):
    """The smallest signed distance (a) of the point past the piece's end planes (inf: none)."""
    depth = math.inf
    for k in range(int(vp[o + 11])):
        q = o + 12 + 4 * k
        depth = min(depth, vp[q] * x + vp[q + 1] * y + vp[q + 2] * z - vp[q + 3])
    return depth


#: Margin (a) by which ``_wall_network``'s interval arithmetic on a row must clear a
#: capsule or an end plane to decide a voxel; far above the rounding of the roots it solves
#: (below 1e-6 a for radii up to 1e3 a).
ROW_MARGIN = 1e-3
#: Squared sine between the rows and a piece's axis below which the rows count as parallel to it.
_PARALLEL = 1e-10
#: Values per candidate piece in ``_wall_network``'s table, in the robot's frame: start
#: ``A`` (3), unit axis (3), length, padded inner and outer capsule radii (:data:`ROW_MARGIN` in
#: and out), the axis' squared sine to the rows and its inverse, the inverse of its cosine (0:
#: none), the number of end planes, and two planes as (normal (3), value at the robot).
_ROW_WIDTH = 21


@njit(cache=True, _nrt=False)
def _frame_piece(vp, o, x0, y0, z0, p, q1, q2, table, c):
    """Piece ``vp[o:]`` in the robot's frame ``(p, q1, q2)`` about ``(x0, y0, z0)`` into ``table[c]``."""
    dx, dy, dz = vp[o] - x0, vp[o + 1] - y0, vp[o + 2] - z0
    ux, uy, uz = vp[o + 3], vp[o + 4], vp[o + 5]
    table[c, 0] = dx * p[0] + dy * p[1] + dz * p[2]
    table[c, 1] = dx * q1[0] + dy * q1[1] + dz * q1[2]
    table[c, 2] = dx * q2[0] + dy * q2[1] + dz * q2[2]
    table[c, 3] = ux * p[0] + uy * p[1] + uz * p[2]
    table[c, 4] = ux * q1[0] + uy * q1[1] + uz * q1[2]
    table[c, 5] = ux * q2[0] + uy * q2[1] + uz * q2[2]
    table[c, 6] = vp[o + 6]
    table[c, 7] = min(vp[o + 7], vp[o + 8]) - ROBOT_RADIUS - ROW_MARGIN
    table[c, 8] = max(vp[o + 7], vp[o + 8]) - ROBOT_RADIUS + ROW_MARGIN
    table[c, 9] = table[c, 3] * table[c, 3] + table[c, 4] * table[c, 4]
    table[c, 10] = 1.0 / table[c, 9] if table[c, 9] >= _PARALLEL else 0.0
    table[c, 11] = 1.0 / table[c, 5] if abs(table[c, 5]) > 1e-200 else 0.0
    table[c, 12] = vp[o + 11]
    for k in range(int(vp[o + 11])):
        q = o + 12 + 4 * k
        r = 13 + 4 * k
        table[c, r] = vp[q] * p[0] + vp[q + 1] * p[1] + vp[q + 2] * p[2]
        table[c, r + 1] = vp[q] * q1[0] + vp[q + 1] * q1[1] + vp[q + 2] * q1[2]
        table[c, r + 2] = vp[q] * q2[0] + vp[q + 1] * q2[1] + vp[q + 2] * q2[2]
        table[c, r + 3] = vp[q] * x0 + vp[q + 1] * y0 + vp[q + 2] * z0 - vp[q + 3]


@njit(cache=True, _nrt=False)
def _capsule_span(table, c, radius, wa, wb, cross, h0, outer):
    """``(lo, hi)``: the stretch of a row inside the capsule of ``radius`` about the axis segment
    of candidate ``c`` of ``table`` (:func:`_frame_piece`), in the row's coordinate along ``q2`` from the
    piece's start; ``lo > hi`` where the row misses it. The row passes ``(wa, wb)`` off the start
    across the frame (along ``p``, ``q1``), ``cross`` and ``h0`` are that offset's 2-D cross and
    dot products with the axis. A row parallel to the axis (:data:`_PARALLEL`) that comes near
    it gets the whole line as the ``outer`` span and nothing as an inner one."""
    ua, ub, ug, length, sin2, inv_ug = table[c, 3], table[c, 4], table[c, 5], table[c, 6], table[c, 9], table[c, 11]
    if radius <= 0.0:
        return 1.0, -1.0
    if sin2 < _PARALLEL:
        if not outer or math.sqrt(wa * wa + wb * wb) - length * math.sqrt(sin2) > radius:
            return 1.0, -1.0
        return -math.inf, math.inf
    disc = sin2 * radius * radius - cross * cross  # Lagrange's identity: no cancellation
    if disc < 0.0:
        return 1.0, -1.0  # the row misses the infinite cylinder, so the capsule too
    root = math.sqrt(disc)
    lo, hi = (h0 * ug - root) * table[c, 10], (h0 * ug + root) * table[c, 10]
    clipped = False
    if inv_ug != 0.0:
        t0, t1 = -h0 * inv_ug, (length - h0) * inv_ug
        if t0 > t1:
            t0, t1 = t1, t0
        if t0 > lo:
            lo, clipped = t0, True
        if t1 < hi:
            hi, clipped = t1, True
    elif not 0.0 <= h0 <= length:
        lo, hi, clipped = 1.0, -1.0, True
    if not clipped:
        return lo, hi  # both ends on the cylinder: the capsule's stretch
    if lo > hi:
        lo, hi = math.inf, -math.inf
    for end in range(2):  # the capsule is convex: its stretch is the hull with the end balls'
        ea, eb = wa - end * length * ua, wb - end * length * ub
        rest = radius * radius - ea * ea - eb * eb
        if rest > 0.0:
            w = math.sqrt(rest)
            centre = end * length * ug
            lo, hi = min(lo, centre - w), max(hi, centre + w)
    return lo, hi


@njit(cache=True, _nrt=False)
def _voxel_span(table, c, lo, hi, oi, oj, margin, off, inv_width):
    """``(k0, k1)``: the voxels of the row whose coordinate ``off[k]`` (from the robot) lies in
    ``[lo, hi]`` and at least ``margin`` on the lumen side of each of the piece's end planes
    (``k0 > k1``: none)."""
    for k in range(int(table[c, 12])):
        r = 13 + 4 * k
        slope = table[c, r + 2]
        level = margin - table[c, r + 3] - oi * table[c, r] - oj * table[c, r + 1]  # the plane needs slope * s >= level
        if slope > 0.0:
            lo = max(lo, level / slope)
        elif slope < 0.0:
            hi = min(hi, level / slope)
        elif level > 0.0:
            return 1, 0
    n = off.shape[0]
    if not (lo <= hi and lo <= off[n - 1] and hi >= off[0]):
        return 1, 0
    half = 0.5 * (n - 1)
    k0 = max(0, int(math.ceil(max(lo, 2.0 * off[0]) * inv_width + half)))
    k1 = min(n - 1, int(math.floor(min(hi, 2.0 * off[n - 1]) * inv_width + half)))
    return k0, k1


@njit(cache=True, _nrt=False)
def _inner_holds(table, c, wa, wb, s, oi, oj):
    """Whether the point ``s`` along the row (from the robot) lies in candidate ``c``'s smaller
    padded capsule and behind its end planes, each by :data:`ROW_MARGIN` (radius and planes of
    ``table[c]``); ``(wa, wb)`` is the row's offset from the piece's start across the frame."""
    g = s - table[c, 2]
    h = wa * table[c, 3] + wb * table[c, 4] + g * table[c, 5]
    t = min(max(h, 0.0), table[c, 6])
    radius = table[c, 7]
    if radius <= 0.0 or wa * wa + wb * wb + g * g + t * (t - 2.0 * h) >= radius * radius:
        return False
    for k in range(int(table[c, 12])):
        r = 13 + 4 * k
        if table[c, r + 3] + oi * table[c, r] + oj * table[c, r + 1] + s * table[c, r + 2] < ROW_MARGIN:
            return False
    return True


@njit(cache=True, _nrt=False)
def _plane_rows(table, c, oi, off, inv_width):
    """``(j0, j1)``: the rows of the voxel plane at ``oi`` along ``p`` that candidate ``c``'s larger
    capsule can reach: those within its radius, along ``q1``, of its axis points within its
    radius of the plane (``j0 > j1``: none)."""
    radius, ua, length = table[c, 8], table[c, 3], table[c, 6]
    t0, t1 = 0.0, length
    if ua != 0.0:
        e0, e1 = (oi - radius - table[c, 0]) / ua, (oi + radius - table[c, 0]) / ua
        t0, t1 = max(t0, min(e0, e1)), min(t1, max(e0, e1))
        if t0 > t1:
            return 1, 0
    elif abs(oi - table[c, 0]) > radius:
        return 1, 0
    b0, b1 = table[c, 1] + t0 * table[c, 4], table[c, 1] + t1 * table[c, 4]
    n = off.shape[0]
    half = 0.5 * (n - 1)
    lo, hi = max(min(b0, b1) - radius, 2.0 * off[0]), min(max(b0, b1) + radius, 2.0 * off[n - 1])
    return max(0, int(math.ceil(lo * inv_width + half))), min(n - 1, int(math.floor(hi * inv_width + half)))


@njit(cache=True)
def _wall_network(vp, x0, y0, z0, p, q1, q2, off, reach, flat):
    """A network's wall into ``flat``. A piece's round cone lies between the capsules of its
    smaller and larger radius about its axis segment, so only pieces whose larger capsule
    (padded) comes within ``reach`` of the robot can hold a voxel; if one holds the whole ball
    of radius ``reach`` by :data:`MARGIN`, no voxel is blocked. Else each row of voxels (along
    ``q2``) is cut by each candidate's padded capsules and end planes, solved on the row
    (:func:`_capsule_span`, :func:`_voxel_span`): a voxel :data:`ROW_MARGIN` inside some
    candidate's smaller capsule and behind its planes is free, one that far outside every
    candidate's larger capsule or past its planes is blocked, and only the few in between get
    the exact test (:func:`~microbot_rl.world.round_cones.piece_contains` of each candidate).
    The smaller capsule and the planes bound a convex set, so when the first and last voxels
    of the larger capsule's stretch lie in it (:func:`_inner_holds`), all voxels between do."""
    n = off.shape[0]
    inv_width = 1.0 / (off[1] - off[0]) if n > 1 else 1.0
    cand = np.empty(piece_count(vp), np.int64)
    depth = np.empty(piece_count(vp))
    m = 0
    for i in range(piece_count(vp)):
        o = piece_offset(vp, i)
        r_in = min(vp[o + 7], vp[o + 8]) - ROBOT_RADIUS
        r_out = max(vp[o + 7], vp[o + 8]) - ROBOT_RADIUS
        d = math.sqrt(segment_distance2(vp, o, x0, y0, z0))
        if d + reach + MARGIN < r_in and _plane_depth(vp, o, x0, y0, z0) - reach - MARGIN > 0.0:
            flat[:] = False
            return
        if d < reach + r_out + MARGIN:
            c = m  # keep the candidates deepest around the robot first: their rows fill up soonest
            while c > 0 and depth[c - 1] > d - r_in:
                cand[c], depth[c] = cand[c - 1], depth[c - 1]
                c -= 1
            cand[c], depth[c] = o, d - r_in
            m += 1
    table = np.empty((m, _ROW_WIDTH))
    for c in range(m):
        _frame_piece(vp, cand[c], x0, y0, z0, p, q1, q2, table, c)
    maybe = np.empty((2 * m, 2), np.int64)  # voxel ranges of a row that need the exact test
    rows = np.empty((m, 2), np.int64)
    for i in range(n):
        oi = off[i]
        for c in range(m):
            rows[c, 0], rows[c, 1] = _plane_rows(table, c, oi, off, inv_width)
        for j in range(n):
            oj = off[j]
            v = (i * n + j) * n
            for k in range(n):
                flat[v + k] = True
            n_maybe = 0
            for c in range(m):
                if j < rows[c, 0] or j > rows[c, 1]:
                    continue
                wa, wb = oi - table[c, 0], oj - table[c, 1]
                cross = wa * table[c, 4] - wb * table[c, 3]
                if table[c, 9] >= _PARALLEL and cross * cross > table[c, 9] * table[c, 8] * table[c, 8]:
                    continue  # the row misses the larger capsule's infinite cylinder
                h0 = wa * table[c, 3] + wb * table[c, 4]
                lo, hi = _capsule_span(table, c, table[c, 8], wa, wb, cross, h0, True)
                k0, k1 = _voxel_span(table, c, lo + table[c, 2], hi + table[c, 2], oi, oj, -ROW_MARGIN, off, inv_width)
                if k0 > k1:
                    continue
                if _inner_holds(table, c, wa, wb, off[k0], oi, oj) and _inner_holds(table, c, wa, wb, off[k1], oi, oj):
                    f0, f1 = k0, k1
                else:
                    lo, hi = _capsule_span(table, c, table[c, 7], wa, wb, cross, h0, False)
                    f0, f1 = _voxel_span(table, c, lo + table[c, 2], hi + table[c, 2], oi, oj, ROW_MARGIN, off, inv_width)
                    if f0 > f1:
                        f0, f1 = k1 + 1, k1
                for k in range(f0, f1 + 1):
                    flat[v + k] = False
                if f0 == 0 and f1 == n - 1:
                    n_maybe = 0
                    break
                maybe[n_maybe, 0], maybe[n_maybe, 1] = k0, f0 - 1
                maybe[n_maybe + 1, 0], maybe[n_maybe + 1, 1] = f1 + 1, k1
                n_maybe += 2
            if n_maybe == 0:
                continue
            bx = x0 + oi * p[0] + oj * q1[0]
            by = y0 + oi * p[1] + oj * q1[1]
            bz = z0 + oi * p[2] + oj * q1[2]
            for r in range(n_maybe):
                for k in range(maybe[r, 0], maybe[r, 1] + 1):
                    if not flat[v + k]:
                        continue
                    x, y, z = bx + off[k] * q2[0], by + off[k] * q2[1], bz + off[k] * q2[2]
                    for c in range(m):
                        if piece_contains(vp, cand[c], x, y, z, ROBOT_RADIUS, 0.0):
                            flat[v + k] = False
                            break


@njit(cache=True)
def _wall_points(sa, x0, y0, z0, p, q1, q2, off, flat):
    """Every voxel through :func:`blocked_points` (walls without a lattice path; RBCs included)."""
    n = off.shape[0]
    pts = np.empty((n * n * n, 3))
    v = 0
    for i in range(n):
        ax = x0 + off[i] * p[0]
        ay = y0 + off[i] * p[1]
        az = z0 + off[i] * p[2]
        for j in range(n):
            bx = ax + off[j] * q1[0]
            by = ay + off[j] * q1[1]
            bz = az + off[j] * q1[2]
            for k in range(n):
                pts[v, 0] = bx + off[k] * q2[0]
                pts[v, 1] = by + off[k] * q2[1]
                pts[v, 2] = bz + off[k] * q2[2]
                v += 1
    blocked_points(sa, pts, flat)


@njit(cache=True, _nrt=False)
def _rbcs_into(rbcs, low, dims, start, items, x0, y0, z0, p, q1, q2, off, width, cube, reach, flat):
    """Or into ``flat`` every voxel inside a padded RBC: each RBC whose bounding sphere (plus
    :data:`MARGIN`) comes within ``cube`` of the robot goes through :func:`_rbc_into`; only
    the buckets within ``reach`` are looked at."""
    bx0, bx1 = _bucket_span(x0, reach, low[0], dims[0])
    by0, by1 = _bucket_span(y0, reach, low[1], dims[1])
    bz0, bz1 = _bucket_span(z0, reach, low[2], dims[2])
    for bx in range(bx0, bx1 + 1):
        for by in range(by0, by1 + 1):
            for bz in range(bz0, bz1 + 1):
                c = (bx * dims[1] + by) * dims[2] + bz
                for m in range(start[c], start[c + 1]):
                    jr = items[m]
                    dx, dy, dz = rbcs[jr, 0] - x0, rbcs[jr, 1] - y0, rbcs[jr, 2] - z0
                    rho, h = padded_extent(rbcs[jr, 6], ROBOT_RADIUS)
                    bound = cube + math.sqrt(rho * rho + h * h) + MARGIN
                    if dx * dx + dy * dy + dz * dz < bound * bound:
                        _rbc_into(rbcs, jr, dx, dy, dz, x0, y0, z0, p, q1, q2, off, width, flat)


@njit(cache=True, _nrt=False)
def _bucket_span(x, reach, low, dim):
    """The buckets (first, last) along one axis whose centres may lie within ``reach`` of ``x``."""
    return (
        max(0, int(math.floor((x - reach - low) / RBC_BUCKET))),
        min(dim - 1, int(math.floor((x + reach - low) / RBC_BUCKET))),
    )


@njit(cache=True, _nrt=False)
def _row_span(hu, c, a_t, inv_at, perp, inv_perp, radius2, half_height):
    """Where a lattice row meets the cylinder ``rho^2 < radius2``, ``|h| < half_height`` about an
    RBC's axis (voxel units): the interval ``(lo, hi)`` of ``t`` (empty: ``hi = -inf``), the
    RBC's centre at ``t = 0``, with ``h = hu + a_t t`` and ``rho^2 = perp t^2 - 2 a_t hu t + c``.
    A zero ``inv_at`` (``inv_perp``) means ``|a_t|`` (``perp``) is below :data:`_FLAT`: the row
    runs across the axis (along it), and ``h`` (``rho``) is taken constant along it (it varies by
    far less than :data:`MARGIN` over the cube)."""
    lo, hi = -math.inf, math.inf
    if inv_perp != 0.0:
        b = a_t * hu
        disc = b * b - perp * (c - radius2)
        w = math.sqrt(max(disc, 0.0))
        lo = (b - w) * inv_perp
        hi = (b + w) * inv_perp if disc >= 0.0 else -math.inf
    elif c >= radius2:
        hi = -math.inf
    if inv_at != 0.0:
        t1, t2 = (-half_height - hu) * inv_at, (half_height - hu) * inv_at
        lo, hi = max(lo, min(t1, t2)), min(hi, max(t1, t2))
    elif abs(hu) >= half_height:
        hi = -math.inf
    return lo, hi


@njit(cache=True, _nrt=False)
def _rbc_into(rbcs, jr, dx, dy, dz, x0, y0, z0, p, q1, q2, off, width, flat):
    """Or RBC ``jr`` (centre at ``(dx, dy, dz)`` from the robot) into ``flat``: the exact test on
    the voxels in the padded RBC's bounding cylinder (:func:`~microbot_rl.world.rbc.padded_extent`,
    grown by :data:`MARGIN`), row by row along the lattice axis that leaves the fewest rows of
    its box of voxels (:func:`_rbc_rows`)."""
    n = off.shape[0]
    half = 0.5 * (n - 1)
    inv_width = 1.0 / width
    rho, h = padded_extent(rbcs[jr, 6], ROBOT_RADIUS)
    radius, half_height = (rho + MARGIN) * inv_width, (h + MARGIN) * inv_width
    # the RBC's centre and axis in lattice coordinates (voxels)
    li = (dx * p[0] + dy * p[1] + dz * p[2]) * inv_width + half
    lj = (dx * q1[0] + dy * q1[1] + dz * q1[2]) * inv_width + half
    lk = (dx * q2[0] + dy * q2[1] + dz * q2[2]) * inv_width + half
    a0 = rbcs[jr, 3] * p[0] + rbcs[jr, 4] * p[1] + rbcs[jr, 5] * p[2]
    a1 = rbcs[jr, 3] * q1[0] + rbcs[jr, 4] * q1[1] + rbcs[jr, 5] * q1[2]
    a2 = rbcs[jr, 3] * q2[0] + rbcs[jr, 4] * q2[1] + rbcs[jr, 5] * q2[2]
    # the cylinder's half-widths along the lattice axes bound its voxels
    e0 = radius * math.sqrt(a1 * a1 + a2 * a2) + half_height * abs(a0) + _SLACK
    e1 = radius * math.sqrt(a0 * a0 + a2 * a2) + half_height * abs(a1) + _SLACK
    e2 = radius * math.sqrt(a0 * a0 + a1 * a1) + half_height * abs(a2) + _SLACK
    i0, i1 = max(0, int(math.ceil(li - e0))), min(n - 1, int(math.floor(li + e0)))
    j0, j1 = max(0, int(math.ceil(lj - e1))), min(n - 1, int(math.floor(lj + e1)))
    k0, k1 = max(0, int(math.ceil(lk - e2))), min(n - 1, int(math.floor(lk + e2)))
    if i0 > i1 or j0 > j1 or k0 > k1:
        return
    ni, nj, nk = i1 - i0 + 1, j1 - j0 + 1, k1 - k0 + 1
    if ni * nj <= ni * nk and ni * nj <= nj * nk:
        _rbc_rows(
            rbcs, jr, x0, y0, z0, p, q1, q2, off, flat, 2, i0, i1, j0, j1, k0, k1, li, lj, lk, a0, a1, a2, radius, half_height
        )
    elif ni * nk <= nj * nk:
        _rbc_rows(
            rbcs, jr, x0, y0, z0, p, q1, q2, off, flat, 1, i0, i1, k0, k1, j0, j1, li, lk, lj, a0, a2, a1, radius, half_height
        )
    else:
        _rbc_rows(
            rbcs, jr, x0, y0, z0, p, q1, q2, off, flat, 0, j0, j1, k0, k1, i0, i1, lj, lk, li, a1, a2, a0, radius, half_height
        )


@njit(cache=True, _nrt=False)
def _rbc_rows(
    rbcs, jr, x0, y0, z0, p, q1, q2, off, flat, axis, s0, s1, o0, o1, t0, t1, ls, lo, lt, a_s, a_o, a_t, radius, half_height
):
    """The exact test of RBC ``jr`` on the voxels of its bounding cylinder (``radius``,
    ``half_height`` in voxels), or-ed into ``flat``, for rows along lattice ``axis`` (``t``)
    over the box ``[s0, s1] x [o0, o1] x [t0, t1]`` of the other two axes (``s``, ``o``) and
    ``t``; ``(ls, lo, lt)`` and ``(a_s, a_o, a_t)``: the RBC's centre and axis in those
    coordinates. Each row's interval is solved by :func:`_row_span`; voxel centres are computed
    in :meth:`VoxelSensor.voxel_centres`'s order whatever the axis."""
    n = off.shape[0]
    perp = a_s * a_s + a_o * a_o  # 1 - a_t^2, the t^2 coefficient of rho^2 along a row
    inv_at = 1.0 / a_t if abs(a_t) > _FLAT else 0.0
    inv_perp = 1.0 / perp if perp > _FLAT else 0.0
    radius2 = radius * radius
    for s in range(s0, s1 + 1):
        u = s - ls
        for o in range(o0, o1 + 1):
            v = o - lo
            hu = u * a_s + v * a_o
            t_lo, t_hi = _row_span(hu, u * u + v * v - hu * hu, a_t, inv_at, perp, inv_perp, radius2, half_height)
            first = int(math.ceil(min(max(lt + t_lo - _SLACK, t0), t1 + 1.0)))
            last = int(math.floor(max(min(lt + t_hi + _SLACK, t1), t0 - 1.0)))
            for t in range(first, last + 1):
                i, j, k = _lattice_index(axis, s, o, t)
                x = x0 + off[i] * p[0] + off[j] * q1[0] + off[k] * q2[0]
                y = y0 + off[i] * p[1] + off[j] * q1[1] + off[k] * q2[1]
                z = z0 + off[i] * p[2] + off[j] * q1[2] + off[k] * q2[2]
                flat[(i * n + j) * n + k] |= rbc_contains(rbcs, jr, x, y, z, ROBOT_RADIUS, ROBOT_RADIUS)


@njit(cache=True, _nrt=False)
def _lattice_index(axis, s, o, t):
    """Voxel ``(i, j, k)`` at ``t`` on the row ``(s, o)`` of the rows along lattice ``axis``."""
    if axis == 0:
        return t, s, o
    if axis == 1:
        return s, t, o
    return s, o, t


@njit(cache=True, parallel=True)
def _sense(sa: SceneArrays, pos, ori, n, width, out):
    """The cubes of a batch, object by object (module doc); equal to :func:`_sense_points`."""
    kind, vp, rbcs = sa.kind, sa.vparams, sa.rbcs
    half = 0.5 * (n - 1)
    off = np.empty(n)
    for i in range(n):
        off[i] = (i - half) * width
    plane_j, plane_k = np.empty(n * n), np.empty(n * n)
    for v in range(n * n):
        plane_j[v], plane_k[v] = off[v // n], off[v % n]
    cube = half * width * math.sqrt(3.0)  # farthest voxel centre from the robot
    biggest = 0.0
    for j in range(rbcs.shape[0]):
        rho, h = padded_extent(rbcs[j, 6], ROBOT_RADIUS)
        biggest = max(biggest, math.sqrt(rho * rho + h * h))
    reach = cube + biggest + MARGIN  # an RBC centre farther off touches no voxel
    low, dims, start, items = _rbc_buckets(rbcs, RBC_BUCKET)
    flat = out.reshape(pos.shape[0], n * n * n)
    for b in prange(pos.shape[0]):
        q1x, q1y, q1z, q2x, q2y, q2z = steering_frame(ori[b, 0], ori[b, 1], ori[b, 2])
        p, q1, q2 = (ori[b, 0], ori[b, 1], ori[b, 2]), (q1x, q1y, q1z), (q2x, q2y, q2z)
        x0, y0, z0 = pos[b, 0], pos[b, 1], pos[b, 2]
        if kind == FREE:
            flat[b, :] = False
        elif kind == STRAIGHT:
            _wall_straight(vp, x0, y0, z0, p, q1, q2, off, plane_j, plane_k, cube, flat[b])
        elif kind == NETWORK:
            _wall_network(vp, x0, y0, z0, p, q1, q2, off, cube, flat[b])
        else:
            _wall_points(sa, x0, y0, z0, p, q1, q2, off, flat[b])
            continue
        _rbcs_into(rbcs, low, dims, start, items, x0, y0, z0, p, q1, q2, off, width, cube, reach, flat[b])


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
        return self._fill(_sense, arrays, pos, ori, out)

    def sense_points(self, arrays: SceneArrays, pos: np.ndarray, ori: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """The same cubes voxel by voxel through :func:`~microbot_rl.world.scene.blocked_points`:
        the reference :meth:`sense` equals bit for bit (slower)."""
        return self._fill(_sense_points, arrays, pos, ori, out)

    def _fill(self, kernel, arrays: SceneArrays, pos: np.ndarray, ori: np.ndarray, out: np.ndarray | None) -> np.ndarray:
        pos = np.ascontiguousarray(pos, dtype=np.float64).reshape(-1, 3)
        ori = np.asarray(ori, dtype=np.float64).reshape(-1, 3)
        ori = np.ascontiguousarray(ori / np.linalg.norm(ori, axis=1, keepdims=True))
        if out is None:
            out = np.empty((pos.shape[0], *self.shape), dtype=np.uint8)
        kernel(arrays, pos, ori, self.size, self.voxel_width, out.view(np.bool_))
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
