"""Packed placement of red blood cells: physiological hematocrit (``world.placement: packed``).

Random sequential addition (:mod:`~microbot_rl.world.rbc_placement`) places each RBC once, at
full size, where it fits; thin discs jam it early (near 15 % in R50, 9.4-9.8 % in R12), below
the 8-50 % of blood. This module grows the RBCs instead, a Monte Carlo form of
Lubachevsky-Stillinger compression:

1. the scales ``s_j`` are drawn as for sequential addition (:func:`draw_scales`, the same
   draws for a seed), so the achieved fraction misses the request by at most half an RBC;
2. every RBC is inserted at a reduced scale ``lambda_0 s_j`` (``lambda_0^3`` times the request
   is :data:`START_FRACTION`), where random sequential addition never jams; the candidate
   centres come from :meth:`Vessel.sample_inside`;
3. sweeps in a seeded random order give each active RBC a trial move (a Gaussian displacement
   and axis tilt, the moves of :mod:`~microbot_rl.world.rbc_motion`) and a trial growth by its
   own factor (grown 1.5x on success, halved on failure); growth is capped at ``(lambda_min +
   GROWTH_LEAD) s_j``, ``lambda_min`` the smallest ``sigma_j / s_j``, so the RBCs grow
   together and none is caged by full-size neighbours; the step adapts to 30-50 % acceptance;
4. an RBC is active while it lags (more than :data:`LAG_TOLERANCE` below the cap, or below full
   size once the cap is) or lies within :data:`ACTIVE_REACH` bounding radii of one that lags:
   most RBCs wait at the cap for the smallest, and only its neighbourhood needs to move for it
   to grow, so a sweep costs the lagging regions, not the whole map;
5. while ``lambda_min`` stalls, the few smallest RBCs try random poses elsewhere in the lumen
   at 2 % more than their scale (:data:`RELOCATE_AFTER`): a caged RBC may find a larger hole;
6. it stops when every RBC has its full scale (the convergence criterion: exact, nothing is
   left smaller); when ``lambda_min`` grows by less than 1e-3 in :data:`STALL_SWEEPS` sweeps
   (the packing has jammed) it stops too if the fraction is already within half a mean RBC of
   the request (half the smallest RBC) and no RBC is below the population's smallest scale (the few jammed ones keep
   the scale they reached), and raises :class:`PlacementError` otherwise.

Why growth rather than inserting every RBC at full size and relaxing the overlaps away: a move
is accepted only if the RBC overlaps nothing, so the state is overlap-free after every move,
the test of a move is the same exact one as sequential addition's (a partial packing is valid
at any time), and only one overlap test is needed, not an overlap measure for these nonconvex
discs. Growth from a dilute fluid reaches 25 % in R25 and R50 and 10 % in R12 on every seed
tested (``tests/test_rbc_packing.py``); above :data:`~microbot_rl.world.spec.MAX_PACKED_FRACTION`
a request is refused before any work.

The overlap test is the occupancy grid's (:class:`OccupancyGrid`, the same voxel edge, origin,
conservative raster and wall rule): each RBC marks every voxel whose centre lies within half a
voxel diagonal of it, and a pose is accepted only if its voxels are free and inside the padded
lumen, so two RBCs with disjoint voxels cannot overlap, exactly. Here the grid holds each voxel's
owner (``uint16``: 0 free, ``j + 1`` RBC ``j``, :data:`WALL` outside the lumen), so a trial needs
no clearing; a test reads each voxel column's labels once, branch-free, and runs the shape test
only in columns that meet another owner; the shape test is ``rbc_contains``'s without its square
root, widened by ``_SHAPE_MARGIN`` (1e-9 a) so that rounding can only add voxels.

The sweeps' time is almost all in passes over RBC rasters, each about a thousand short voxel
columns of a grid far larger than the cache, and a column's fixed cost (its span, the runs it
lies in, fetching them) outweighs the few dozen voxels in it: the time follows the number of
passes. So a trial makes as few as it can. A move and the growth at the pose it reaches are
tested in one pass (``_fits_grown``: the grown RBC at a pose holds the smaller one, and one
label scan serves both); an accepted move clears the old raster and writes the new one in one
pass (``_retrace``); a growth in place tests and writes in one pass and, at the first column
that meets another owner, retraces the columns it wrote back (``_grow``). A move's test
visits the columns from the side it moved to, where a failing move most often meets its
neighbour, so it stops sooner. The grid is stored in runs of :data:`Z_RUN` voxels along z, the
runs at one height side by side in ``(x, y)`` (:func:`blocked_labels`, written so directly by
:func:`blocked_wall_labels`): the columns an RBC covers then lie in a few contiguous stretches
the cache's prefetcher streams in; a label scan takes a whole run in a fixed-length masked loop,
the shape test fixed chunks of :data:`CHUNK` voxels, which the compiler vectorises. None of this
changes a decision: each test answers what the separate passes answered and leaves the same
labels, so a seed gives the same RBCs to the bit as the one-pass-per-test code did. The wall is
read once through :meth:`Vessel.outside` (``_wall_slices``: voxel by voxel only near the
wall), so any :class:`Vessel` (a network included) works through its generic API (``outside``,
``sample_inside``, ``volume``, ``bounds``, ``slope``). The final RBCs are disjoint on a fresh
:class:`OccupancyGrid`, so :class:`~microbot_rl.world.rbc_motion.RBCMotion` moves them with its
usual invariant.

Deterministic for a seed: every random number comes from ``numpy.random.default_rng(seed)``
and the compiled sweep is sequential.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from numba import njit

from microbot_rl.errors import PlacementError, check_int
from microbot_rl.world.rbc import (
    CENTRE_HALF,
    H_PAD_FACTOR,
    HALF_HEIGHT,
    RIM_RADIUS,
    RIM_SLOPE,
    SCALE_MAX,
    SCALE_MIN,
    bounding_radius,
    random_axes,
    rbc_contains,
    rbc_volume,
)
from microbot_rl.world.rbc_placement import OccupancyGrid, draw_scales, footprint_box
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import Vessel

#: Label of a voxel outside the padded lumen; RBC ``j`` is ``j + 1``, a free voxel 0.
WALL = 65535
#: Voxels per run of the label grid's layout (:func:`blocked_labels`): a column is stored in
#: runs of this many voxels (128 bytes), the runs at one height side by side in ``(x, y)``, so
#: that the columns an RBC covers lie close together in memory.
Z_RUN = 64
#: Edge (voxels) of the blocks :func:`wall_labels` decides at once where the wall is far.
WALL_BLOCK = 8
#: Voxels of a run the shape test takes at once, in a fixed-length loop the compiler vectorises.
CHUNK = 16
#: A column count above any box's (``_retrace`` of every column).
ALL_COLUMNS = 1 << 62
#: RBC volume fraction at which the reduced RBCs are inserted (random sequential addition of
#: full-size RBCs reaches 9 % in R12, so reduced ones at this fraction never jam).
START_FRACTION = 0.05
#: How far (in ``sigma_j / s_j``) an RBC may grow ahead of the smallest one.
GROWTH_LEAD = 0.05
#: Sweeps without growth of the smallest RBC (by 1e-3 of its scale) that count as jammed.
STALL_SWEEPS = 300
#: While the smallest RBC stalls, every this many sweeps the smallest :data:`RELOCATE_COUNT`
#: RBCs try random poses elsewhere (a caged RBC may find a larger hole than its neighbours open).
RELOCATE_AFTER = 10
RELOCATE_COUNT = 3
#: An RBC lags while it is smaller than the cap less this (in ``sigma_j / s_j``; none once the
#: cap is full size): only lagging RBCs and those near them move in a sweep.
LAG_TOLERANCE = 0.005
#: Centre distance (in bounding radii of the largest RBC) within which an RBC moves with a
#: lagging one: two reach every RBC that can touch it, three part of the next shell too.
ACTIVE_REACH = 3.0
#: Highest growth factor per trial.
MAX_GROWTH = 0.2
#: Margin (a) by which the cylinder bounding an RBC's raster is grown before a voxel column is
#: skipped: only columns that no voxel of the exact test can reach are skipped.
_COLUMN_MARGIN = 0.05
#: Margin (a) by which the packing's shape test exceeds ``rbc_contains``: the label grid's
#: rasters hold :class:`OccupancyGrid`'s whatever the rounding, so disjoint labels mean
#: disjoint occupancy rasters exactly.
_SHAPE_MARGIN = 1e-9


@njit(cache=True)
def _column_range(dx, dy, nx, ny, nz, inv_nz, inv_quad, r_lim, h_lim):
    """Interval of ``t = z - c_z`` where the column at offset ``(dx, dy)`` from an RBC's centre
    (axis ``n``; ``inv_nz = 1 / n_z``, ``inv_quad = 1 / (1 - n_z^2)``, 0 where those vanish)
    meets the cylinder ``rho < r_lim, |h| < h_lim`` about it; empty: lo > hi."""
    a = dx * nx + dy * ny
    e = dx * dx + dy * dy
    t_lo, t_hi = -1e30, 1e30
    if inv_nz != 0.0:
        t1 = (-h_lim - a) * inv_nz
        t2 = (h_lim - a) * inv_nz
        t_lo, t_hi = min(t1, t2), max(t1, t2)
    elif abs(a) >= h_lim:
        return 1.0, -1.0
    if inv_quad != 0.0:  # rho^2 = (1 - n_z^2) t^2 - 2 a n_z t + e - a^2 < r_lim^2
        half = a * nz
        disc = half * half - (e - a * a - r_lim * r_lim) / inv_quad
        if disc <= 0.0:
            return 1.0, -1.0
        sq = math.sqrt(disc)
        t_lo = max(t_lo, (half - sq) * inv_quad)
        t_hi = min(t_hi, (half + sq) * inv_quad)
    elif e >= r_lim * r_lim:
        return 1.0, -1.0
    return t_lo, t_hi


@njit(cache=True, inline="always")
def _in_shape(dz, a, e, nz, rho_max2, h_0, slope2):
    """Whether the voxel at ``dz`` (a) along a column, ``a`` and ``e`` the column's terms, lies
    in the widened shape (:func:`_visit`); branch-free, so that a column's loop vectorises."""
    h = a + nz * dz
    rho2 = e + dz * dz - h * h
    excess = abs(h) - h_0
    return (rho2 < rho_max2) & ((excess <= 0.0) | (excess * excess < slope2 * rho2))


@njit(cache=True, inline="always")
def _raster(rbc, origin, vox, delta):
    """The constants of one RBC's raster scan (one packed row): centre, axis, the cylinder
    ``r_lim, h_lim`` that bounds the columns, the shape test's ``rho_max^2, h_0``, the z offset
    ``z_0`` of voxel 0 from the centre, ``1 / n_z``, ``1 / (1 - n_z^2)`` (0 where they vanish)
    and the centre's z in voxels, ``k_shift``."""
    s = rbc[0, 6]
    nz = rbc[0, 5]
    r_lim = RIM_RADIUS * s + delta + _COLUMN_MARGIN
    h_lim = HALF_HEIGHT * s + 1.25 * delta + _COLUMN_MARGIN  # the test reaches |h| < 1.3 s + 1.22 delta
    # rbc_contains(rho < 4 s + delta, |h| - 0.5 s - 0.2 rho < H_PAD_FACTOR delta) without the
    # square root: rho^2 < rho_max^2 and (|h| - h_0 <= 0 or (|h| - h_0)^2 < 0.04 rho^2)
    rho_max2 = (RIM_RADIUS * s + delta + _SHAPE_MARGIN) ** 2
    h_0 = CENTRE_HALF * s + H_PAD_FACTOR * delta + _SHAPE_MARGIN
    z_0 = origin[2] + 0.5 * vox - rbc[0, 2]
    inv_nz = 1.0 / nz if abs(nz) > 1e-9 else 0.0
    inv_quad = 1.0 / (1.0 - nz * nz) if 1.0 - nz * nz > 1e-9 else 0.0
    k_shift = (rbc[0, 2] - origin[2]) * (1.0 / vox) - 0.5
    return rbc[0, 0], rbc[0, 1], rbc[0, 3], rbc[0, 4], nz, r_lim, h_lim, rho_max2, h_0, z_0, inv_nz, inv_quad, k_shift


@njit(cache=True, inline="always")
def _column(p, origin, vox, ix, iy, k_lo, k_hi):
    """Voxel column ``(ix, iy)`` of the raster ``p`` (:func:`_raster`): the z-index span
    ``[k0, k1]`` (clipped to ``[k_lo, k_hi]``; empty: ``k1 < k0``) holding every voxel of the
    shape in the column, and the column's terms ``a = d . n`` and ``e = |d|^2`` (``d`` its
    offset in x, y from the centre)."""
    cx, cy, nx, ny, nz, r_lim, h_lim, _, _, _, inv_nz, inv_quad, k_shift = p
    dx = origin[0] + (ix + 0.5) * vox - cx
    dy = origin[1] + (iy + 0.5) * vox - cy
    t_lo, t_hi = _column_range(dx, dy, nx, ny, nz, inv_nz, inv_quad, r_lim, h_lim)
    if t_hi < t_lo:
        return 1, 0, 0.0, 0.0
    inv_vox = 1.0 / vox
    k0 = max(k_lo, int(math.floor(k_shift + t_lo * inv_vox)) - 1)
    k1 = min(k_hi, int(math.ceil(k_shift + t_hi * inv_vox)) + 1)
    return k0, k1, dx * nx + dy * ny, dx * dx + dy * dy


@njit(cache=True)
def _visit(labels, shape, origin, vox, delta, rbc, me, mode):
    """The raster of RBC ``rbc`` (one packed row) on the label grid (:func:`blocked_labels`'s
    layout, ``shape`` the voxel grid's): the voxels :class:`OccupancyGrid` marks for it (its
    box, its conservative test), widened by :data:`_SHAPE_MARGIN` so that it holds them
    whatever the rounding.

    mode 0: True if the raster lies in the grid and meets no label but 0 and ``me``;
    1: write ``me`` on the raster (voxels already ``me`` are kept: a grown RBC's raster holds
    its old one); 2: clear ``me`` from the voxels it may hold.

    A column's voxels are visited run by run (:data:`Z_RUN`); the label scans (modes 0 and 2)
    take a whole run in a fixed-length, branch-free loop masked to the column's span, the
    shape test (mode 1 and the columns where mode 0 meets another label) chunks of
    :data:`CHUNK` voxels: fixed trip counts that the compiler vectorises.
    """
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    inside = footprint_box(rbc, origin, vox, shape, delta, lo, hi)
    if mode == 0 and not inside:
        return False
    p = _raster(rbc, origin, vox, delta)
    nz, rho_max2, h_0, z_0 = p[4], p[7], p[8], p[9]
    slope2 = RIM_SLOPE * RIM_SLOPE
    label = np.uint16(me)
    free = np.uint16(0)
    for ix in range(lo[0], hi[0] + 1):
        for iy in range(lo[1], hi[1] + 1):
            k0, k1, a, e = _column(p, origin, vox, ix, iy, lo[2], hi[2])
            if k1 < k0:
                continue
            foreign = mode == 1  # mode 0: most columns meet no other label, one cheap scan decides
            for run in range(k0 // Z_RUN, k1 // Z_RUN + 1):
                voxels = labels[run, ix, iy]
                first, stop = max(k0 - run * Z_RUN, 0), min(k1 - run * Z_RUN, Z_RUN - 1) + 1
                if mode == 2:
                    for iz in range(Z_RUN):
                        voxels[iz] = free if (iz >= first) & (iz < stop) & (voxels[iz] == label) else voxels[iz]
                elif mode == 0:
                    for iz in range(Z_RUN):
                        foreign |= (iz >= first) & (iz < stop) & (voxels[iz] != free) & (voxels[iz] != label)
            if not foreign:
                continue
            hit = False
            for run in range(k0 // Z_RUN, k1 // Z_RUN + 1):
                voxels = labels[run, ix, iy]
                base = run * Z_RUN
                first, stop = max(k0 - base, 0), min(k1 - base, Z_RUN - 1) + 1
                for chunk in range(first // CHUNK, (stop - 1) // CHUNK + 1):
                    for lane in range(CHUNK):
                        iz = chunk * CHUNK + lane
                        v = voxels[iz]
                        marked = (
                            (iz >= first) & (iz < stop) & _in_shape(z_0 + (base + iz) * vox, a, e, nz, rho_max2, h_0, slope2)
                        )
                        other = (v != free) & (v != label)
                        if mode == 1:
                            voxels[iz] = label if marked else v
                        else:
                            hit |= marked & other
            if hit:
                return False
    return True


@njit(cache=True)
def _retrace(labels, shape, origin, vox, delta, old, new, me, columns):
    """Move RBC ``me``'s raster from pose ``old`` to ``new`` (packed rows) in one pass: what
    clearing it at ``old`` (:func:`_visit` mode 2) then writing it at ``new`` (mode 1) leaves,
    voxel for voxel, visiting each column of the two boxes once; only the first ``columns``
    columns of the box that holds both (x-major order), the others left as they are."""
    lo_a = np.empty(3, np.int64)
    hi_a = np.empty(3, np.int64)
    lo_b = np.empty(3, np.int64)
    hi_b = np.empty(3, np.int64)
    footprint_box(old, origin, vox, shape, delta, lo_a, hi_a)
    footprint_box(new, origin, vox, shape, delta, lo_b, hi_b)
    pa = _raster(old, origin, vox, delta)
    pb = _raster(new, origin, vox, delta)
    nz, rho_max2, h_0, z_0 = pb[4], pb[7], pb[8], pb[9]
    slope2 = RIM_SLOPE * RIM_SLOPE
    label = np.uint16(me)
    free = np.uint16(0)
    x_lo, y_lo, y_hi = min(lo_a[0], lo_b[0]), min(lo_a[1], lo_b[1]), max(hi_a[1], hi_b[1])
    for ix in range(x_lo, max(hi_a[0], hi_b[0]) + 1):
        for iy in range(y_lo, y_hi + 1):
            if (ix - x_lo) * (y_hi - y_lo + 1) + iy - y_lo >= columns:
                return
            k0a, k1a, k0b, k1b, a, e = 1, 0, 1, 0, 0.0, 0.0
            if lo_a[0] <= ix <= hi_a[0] and lo_a[1] <= iy <= hi_a[1]:
                k0a, k1a, _, _ = _column(pa, origin, vox, ix, iy, lo_a[2], hi_a[2])
            if lo_b[0] <= ix <= hi_b[0] and lo_b[1] <= iy <= hi_b[1]:
                k0b, k1b, a, e = _column(pb, origin, vox, ix, iy, lo_b[2], hi_b[2])
            if k1a < k0a and k1b < k0b:
                continue
            k0 = k0b if k1a < k0a else (k0a if k1b < k0b else min(k0a, k0b))
            k1 = k1b if k1a < k0a else (k1a if k1b < k0b else max(k1a, k1b))
            for run in range(k0 // Z_RUN, k1 // Z_RUN + 1):
                voxels = labels[run, ix, iy]
                base = run * Z_RUN
                first, stop = max(k0 - base, 0), min(k1 - base, Z_RUN - 1) + 1
                for chunk in range(first // CHUNK, (stop - 1) // CHUNK + 1):
                    for lane in range(CHUNK):
                        iz = chunk * CHUNK + lane
                        k = base + iz
                        v = voxels[iz]
                        marked = (k >= k0b) & (k <= k1b) & _in_shape(z_0 + k * vox, a, e, nz, rho_max2, h_0, slope2)
                        cleared = (k >= k0a) & (k <= k1a) & (v == label)
                        voxels[iz] = label if marked else (free if cleared else v)


@njit(cache=True)
def _fits_grown(labels, shape, origin, vox, delta, trial, grown, me, toward_x, toward_y):
    """:func:`_visit` mode 0 of the pose ``trial`` at its scale and, if ``grown`` (packed rows)
    has a larger scale, of the same pose at that scale, in one pass: 0 if ``trial`` does not
    fit, 1 if it fits at its scale only (or ``grown`` is no larger), 2 if at both. Stops at the
    first column where ``trial`` meets another label, as mode 0 does; the columns are visited
    from the side ``trial`` moved to (``toward_x``: from high x; ``toward_y``: high y), where a
    move that fails most often meets its neighbour, so that it stops sooner (the answer does
    not depend on the order)."""
    lo_s = np.empty(3, np.int64)
    hi_s = np.empty(3, np.int64)
    lo_g = np.empty(3, np.int64)
    hi_g = np.empty(3, np.int64)
    if not footprint_box(trial, origin, vox, shape, delta, lo_s, hi_s):
        return 0
    grown_fits = footprint_box(grown, origin, vox, shape, delta, lo_g, hi_g) and grown[0, 6] > trial[0, 6]
    ps = _raster(trial, origin, vox, delta)
    pg = _raster(grown, origin, vox, delta)
    nz, rho_s2, h_s, rho_g2, h_g, z_0 = ps[4], ps[7], ps[8], pg[7], pg[8], ps[9]
    slope2 = RIM_SLOPE * RIM_SLOPE
    label = np.uint16(me)
    free = np.uint16(0)
    x_lo, x_hi = min(lo_s[0], lo_g[0]), max(hi_s[0], hi_g[0])
    y_lo, y_hi = min(lo_s[1], lo_g[1]), max(hi_s[1], hi_g[1])
    for n_x in range(x_hi - x_lo + 1):
        ix = x_hi - n_x if toward_x else x_lo + n_x
        for n_y in range(y_hi - y_lo + 1):
            iy = y_hi - n_y if toward_y else y_lo + n_y
            k0s, k1s, k0g, k1g, a, e = 1, 0, 1, 0, 0.0, 0.0
            if lo_s[0] <= ix <= hi_s[0] and lo_s[1] <= iy <= hi_s[1]:
                k0s, k1s, a, e = _column(ps, origin, vox, ix, iy, lo_s[2], hi_s[2])
            if grown_fits and lo_g[0] <= ix <= hi_g[0] and lo_g[1] <= iy <= hi_g[1]:
                k0g, k1g, a, e = _column(pg, origin, vox, ix, iy, lo_g[2], hi_g[2])
            if k1s < k0s and k1g < k0g:
                continue
            k0 = k0g if k1s < k0s else (k0s if k1g < k0g else min(k0s, k0g))
            k1 = k1g if k1s < k0s else (k1s if k1g < k0g else max(k1s, k1g))
            foreign = False
            for run in range(k0 // Z_RUN, k1 // Z_RUN + 1):
                voxels = labels[run, ix, iy]
                first, stop = max(k0 - run * Z_RUN, 0), min(k1 - run * Z_RUN, Z_RUN - 1) + 1
                for iz in range(Z_RUN):
                    foreign |= (iz >= first) & (iz < stop) & (voxels[iz] != free) & (voxels[iz] != label)
            if not foreign:
                continue
            hit_s = False
            hit_g = False
            for run in range(k0 // Z_RUN, k1 // Z_RUN + 1):
                voxels = labels[run, ix, iy]
                base = run * Z_RUN
                first, stop = max(k0 - base, 0), min(k1 - base, Z_RUN - 1) + 1
                for chunk in range(first // CHUNK, (stop - 1) // CHUNK + 1):
                    for lane in range(CHUNK):
                        iz = chunk * CHUNK + lane
                        k = base + iz
                        v = voxels[iz]
                        other = (v != free) & (v != label)
                        dz = z_0 + k * vox
                        hit_s |= other & (k >= k0s) & (k <= k1s) & _in_shape(dz, a, e, nz, rho_s2, h_s, slope2)
                        hit_g |= other & (k >= k0g) & (k <= k1g) & _in_shape(dz, a, e, nz, rho_g2, h_g, slope2)
            if hit_s:
                return 0
            grown_fits &= not hit_g
    return 2 if grown_fits else 1


@njit(cache=True)
def _grow(labels, shape, origin, vox, delta, old, grown, me):
    """Grow RBC ``me`` from ``old`` to ``grown`` (packed rows: the same pose, a larger scale)
    if it fits: :func:`_visit` modes 0 and 1 of ``grown`` in one pass, writing ``me`` column by
    column; a column that meets another label stops it, and the columns written so far are
    retraced back to ``old`` (:func:`_retrace`). Returns whether it grew; the labels are then
    those of mode 1 of ``grown``, else unchanged."""
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    if not footprint_box(grown, origin, vox, shape, delta, lo, hi):
        return False
    lo_old = np.empty(3, np.int64)
    hi_old = np.empty(3, np.int64)
    footprint_box(old, origin, vox, shape, delta, lo_old, hi_old)
    nested = lo[0] <= lo_old[0] and lo[1] <= lo_old[1] and hi_old[0] <= hi[0] and hi_old[1] <= hi[1]
    p = _raster(grown, origin, vox, delta)
    nz, rho_max2, h_0, z_0 = p[4], p[7], p[8], p[9]
    slope2 = RIM_SLOPE * RIM_SLOPE
    label = np.uint16(me)
    free = np.uint16(0)
    for ix in range(lo[0], hi[0] + 1):
        for iy in range(lo[1], hi[1] + 1):
            k0, k1, a, e = _column(p, origin, vox, ix, iy, lo[2], hi[2])
            if k1 < k0:
                continue
            hit = False
            for run in range(k0 // Z_RUN, k1 // Z_RUN + 1):
                voxels = labels[run, ix, iy]
                base = run * Z_RUN
                first, stop = max(k0 - base, 0), min(k1 - base, Z_RUN - 1) + 1
                for chunk in range(first // CHUNK, (stop - 1) // CHUNK + 1):
                    for lane in range(CHUNK):
                        iz = chunk * CHUNK + lane
                        v = voxels[iz]
                        marked = (
                            (iz >= first) & (iz < stop) & _in_shape(z_0 + (base + iz) * vox, a, e, nz, rho_max2, h_0, slope2)
                        )
                        other = (v != free) & (v != label)
                        hit |= marked & other
                        voxels[iz] = label if marked & ~other else v
            if hit:
                # the grown box holds the old one: retracing its columns up to this one restores the old raster
                written = (ix - lo[0]) * (hi[1] - lo[1] + 1) + iy - lo[1] + 1 if nested else ALL_COLUMNS
                _retrace(labels, shape, origin, vox, delta, grown, old, me, written)
                return False
    return True


@njit(cache=True)
def _insert(labels, shape, origin, vox, delta, rbcs, j, candidates):
    """Place RBC ``j`` (its row holds its scale) at the first candidate pose (rows centre,
    axis) where it fits; returns the number of candidates used, or -1 if none fitted."""
    row = np.empty((1, 7))
    row[0, 6] = rbcs[j, 6]
    for k in range(candidates.shape[0]):
        for d in range(6):
            row[0, d] = candidates[k, d]
        if _visit(labels, shape, origin, vox, delta, row, j + 1, 0):
            _visit(labels, shape, origin, vox, delta, row, j + 1, 1)
            for d in range(6):
                rbcs[j, d] = row[0, d]
            return k + 1
    return -1


@njit(cache=True)
def _sweep(labels, shape, origin, vox, delta, rbcs, full, growth, order, noise, step, tilt, cap, active):
    """One trial move and one trial growth per ``active`` RBC in ``order``; ``rbcs`` and
    ``growth`` are updated in place. Returns the accepted moves.

    A move and the growth at its pose are tested in one pass (:func:`_fits_grown`), an
    accepted move rewrites the raster in one pass (:func:`_retrace`), a growth in place is
    tested and written in one pass (:func:`_grow`)."""
    trial = np.empty((1, 7))
    old = np.empty((1, 7))
    bigger = np.empty((1, 7))
    accepted = 0
    for k in range(order.shape[0]):
        j = order[k]
        if not active[j]:
            continue
        me = j + 1
        norm = 0.0
        for d in range(3):
            old[0, d] = rbcs[j, d]
            old[0, 3 + d] = rbcs[j, 3 + d]
            trial[0, d] = rbcs[j, d] + step * noise[k, d]
            trial[0, 3 + d] = rbcs[j, 3 + d] + tilt * noise[k, 3 + d]
            norm += trial[0, 3 + d] ** 2
        norm = math.sqrt(norm)
        for d in range(3):
            trial[0, 3 + d] /= norm
        old[0, 6] = rbcs[j, 6]
        trial[0, 6] = rbcs[j, 6]
        # the growth is tried at the pose the move leaves, and a move does not change the scale
        grown = min(full[j], rbcs[j, 6] * (1.0 + growth[j]), cap * full[j])
        grows = grown > rbcs[j, 6]
        for d in range(6):
            bigger[0, d] = trial[0, d]
        bigger[0, 6] = grown if grows else trial[0, 6]
        fit = _fits_grown(labels, shape, origin, vox, delta, trial, bigger, me, noise[k, 0] >= 0.0, noise[k, 1] >= 0.0)
        if fit:
            accepted += 1
            _retrace(labels, shape, origin, vox, delta, old, bigger if fit == 2 else trial, me, ALL_COLUMNS)
            for d in range(6):
                rbcs[j, d] = trial[0, d]
        elif grows:
            for d in range(6):
                bigger[0, d] = old[0, d]
            if _grow(labels, shape, origin, vox, delta, old, bigger, me):
                fit = 2
        if grows and fit == 2:
            rbcs[j, 6] = grown
            growth[j] = min(MAX_GROWTH, 1.5 * growth[j])
        elif grows:
            growth[j] = max(1e-3, 0.5 * growth[j])
    return accepted


@njit(cache=True)
def _near(centres, lagging, radius, active):
    """``active[i]``: RBC ``i`` lags or its centre lies within ``radius`` (a) of one that does."""
    lag = np.nonzero(lagging)[0]
    r2 = radius * radius
    for i in range(centres.shape[0]):
        active[i] = lagging[i]
        if active[i]:
            continue
        for j in lag:
            d2 = (
                (centres[i, 0] - centres[j, 0]) ** 2
                + (centres[i, 1] - centres[j, 1]) ** 2
                + (centres[i, 2] - centres[j, 2]) ** 2
            )
            if d2 < r2:
                active[i] = True
                break


def _wall_slices(vessel: Vessel, grid: OccupancyGrid) -> Iterator[tuple[int, np.ndarray]]:
    """``(ix, wall)`` for each x slice of ``grid``: ``wall`` ``(ny, nz)`` True at the voxels
    whose centre is outside the lumen padded as :class:`OccupancyGrid` pads it
    (``vessel.outside``).

    Cubes of :data:`WALL_BLOCK` voxels a side are decided by their centre where
    :meth:`Vessel.slope`'s bound settles them (the centre inside with the pad raised by the block's half-diagonal
    ``d`` times ``1 + slope``: every voxel inside; outside with it lowered so: every voxel
    outside); only the voxels of the other blocks, near the wall, are tested one by one. The
    labels are those of the voxel-by-voxel test, exactly (``tests/test_rbc_packing.py``)."""
    shape = np.array(grid.occ.shape)
    b = WALL_BLOCK
    blocks = -(-shape // b)
    centres = [grid.origin[d] + (np.arange(blocks[d]) * b + 0.5 * b) * grid.voxel for d in range(3)]
    block_centres = np.stack(np.meshgrid(*centres, indexing="ij"), axis=-1)
    margin = 0.5 * math.sqrt(3.0) * (b - 1) * grid.voxel * (1.0 + vessel.slope()) + 1e-6
    deep = ~vessel.outside(block_centres, grid.wall_pad + margin, grid.wall_pad + margin)
    far = vessel.outside(block_centres, grid.wall_pad - margin, grid.wall_pad - margin)
    ys = grid.origin[1] + (np.arange(shape[1]) + 0.5) * grid.voxel
    zs = grid.origin[2] + (np.arange(shape[2]) + 0.5) * grid.voxel
    for ix in range(shape[0]):
        bx = ix // b
        near = np.repeat(np.repeat(~(deep[bx] | far[bx]), b, axis=0), b, axis=1)[: shape[1], : shape[2]]
        wall = np.repeat(np.repeat(far[bx], b, axis=0), b, axis=1)[: shape[1], : shape[2]]
        iy, iz = np.nonzero(near)
        points = np.column_stack([np.full(len(iy), grid.origin[0] + (ix + 0.5) * grid.voxel), ys[iy], zs[iz]])
        wall[iy, iz] = vessel.outside(points, grid.wall_pad, grid.wall_pad)
        yield ix, wall


def wall_labels(vessel: Vessel, grid: OccupancyGrid) -> np.ndarray:
    """The label grid ``(nx, ny, nz)`` of an empty vessel: :data:`WALL` at every voxel whose
    centre is outside the padded lumen (``_wall_slices``), else 0."""
    labels = np.zeros(grid.occ.shape, dtype=np.uint16)
    for ix, wall in _wall_slices(vessel, grid):
        labels[ix][wall] = WALL
    return labels


def blocked_wall_labels(vessel: Vessel, grid: OccupancyGrid) -> np.ndarray:
    """``blocked_labels(wall_labels(vessel, grid))``, written slice by slice into the blocked
    layout: the packing's label grid without the ``(nx, ny, nz)`` one (a fresh grid of R50
    H500's size costs more in page faults than in its wall tests)."""
    nx, ny, nz = grid.occ.shape
    runs = -(-nz // Z_RUN)
    blocked = np.empty((runs, nx, ny, Z_RUN), dtype=np.uint16)
    padded = np.ones((ny, runs * Z_RUN), dtype=np.bool_)  # the last run's padding is WALL
    for ix, wall in _wall_slices(vessel, grid):
        padded[:, :nz] = wall
        blocked[:, ix] = np.where(padded, np.uint16(WALL), np.uint16(0)).reshape(ny, runs, Z_RUN).transpose(1, 0, 2)
    return blocked


def blocked_labels(labels: np.ndarray) -> np.ndarray:
    """The label grid ``(nx, ny, nz)`` in the layout the packing reads, ``(runs, nx, ny,
    Z_RUN)``: voxel ``(ix, iy, iz)`` at ``[iz // Z_RUN, ix, iy, iz % Z_RUN]``, the last run
    padded with :data:`WALL` (never visited: the rasters are clipped to ``nz``). A trial reads
    a few dozen voxels of each of about a thousand columns; stored so, the columns next to each
    other in ``y`` are next to each other in memory, and the cache's prefetcher brings them in
    ahead of the scan."""
    nx, ny, nz = labels.shape
    runs = -(-nz // Z_RUN)
    blocked = np.full((runs, nx, ny, Z_RUN), WALL, dtype=np.uint16)
    for run in range(runs):
        stop = min(nz, (run + 1) * Z_RUN)
        blocked[run, :, :, : stop - run * Z_RUN] = labels[:, :, run * Z_RUN : stop]
    return blocked


def unblocked_labels(blocked: np.ndarray, nz: int) -> np.ndarray:
    """The ``(nx, ny, nz)`` grid of :func:`blocked_labels`' layout (for tests)."""
    runs, nx, ny, _ = blocked.shape
    return np.ascontiguousarray(blocked.transpose(1, 2, 0, 3).reshape(nx, ny, runs * Z_RUN)[:, :, :nz])


@dataclass(frozen=True)
class PackingResult:
    """RBCs placed by :func:`pack_rbc_arrays` and how the growth went.

    :param centres: ``(M, 3)`` (a)
    :param axes: ``(M, 3)`` unit symmetry axes
    :param scales: ``(M,)`` scales ``s`` (all full size)
    :param sweeps: growth sweeps run
    """

    centres: np.ndarray
    axes: np.ndarray
    scales: np.ndarray
    sweeps: int


def _fraction(vessel: Vessel, scales: np.ndarray) -> float:
    return float(np.sum(rbc_volume(scales)) / vessel.volume())


def _settled(vessel: Vessel, fraction: float, scales: np.ndarray) -> bool:
    """Whether a jammed packing already meets the request: its fraction within half the smallest
    RBC of ``fraction`` and every RBC, the few still short of their drawn scale included, no
    smaller than the population's smallest scale (:data:`~microbot_rl.world.rbc.SCALE_MIN`)."""
    half_rbc = 0.5 * float(rbc_volume(SCALE_MIN)) / vessel.volume()
    return abs(_fraction(vessel, scales) - fraction) <= half_rbc and float(scales.min()) >= SCALE_MIN


def pack_rbc_arrays(
    vessel: Vessel,
    fraction: float,
    seed: int,
    voxel: float = 0.4,
    max_sweeps: int = 20_000,
) -> PackingResult:
    """RBCs at volume ``fraction`` of ``vessel``'s lumen, grown from small (module doc); only
    the vessel's generic API is used, so any :class:`Vessel` works.

    :raises PlacementError: if the growth jams (the smallest RBC stops growing for
        :data:`STALL_SWEEPS` sweeps) or ``max_sweeps`` run out; the message names
        ``world.rbc_fraction`` and the fraction reached
    """
    check_int("pack_rbc_arrays: max_sweeps", max_sweeps, 1, argument=True)
    rng = np.random.default_rng(seed)
    full = draw_scales(rng, fraction * vessel.volume())
    n = len(full)
    if n >= WALL:
        raise PlacementError(f"world.rbc_fraction = {fraction} asks for {n} RBCs; the packed placement holds {WALL - 1}")
    grid = OccupancyGrid(vessel, voxel)
    shape = np.array(grid.occ.shape, dtype=np.int64)
    labels = blocked_wall_labels(vessel, grid)
    del grid.occ  # the labels replace it
    args = (labels, shape, grid.origin, grid.voxel, grid.delta)
    start = min(1.0, (START_FRACTION / fraction) ** (1 / 3)) if n else 1.0
    rbcs = np.zeros((n, 7))
    rbcs[:, 6] = start * full
    _insert_all(vessel, rng, args, rbcs, fraction, seed)
    growth = np.full(n, 0.05)
    active = np.zeros(n, dtype=np.bool_)
    reach = ACTIVE_REACH * float(bounding_radius(full.max(initial=SCALE_MAX), grid.delta))
    step, stalled, best, sweeps = 1.0, 0, 0.0, 0
    while n and (lam := float(np.min(rbcs[:, 6] / full))) < 1.0:
        if sweeps >= max_sweeps or stalled >= STALL_SWEEPS:
            reached = _fraction(vessel, rbcs[:, 6])
            if stalled >= STALL_SWEEPS and _settled(vessel, fraction, rbcs[:, 6]):
                full = rbcs[:, 6].copy()  # the jammed few keep the scale they reached
                break
            why = f"{max_sweeps} sweeps ran out" if sweeps >= max_sweeps else f"the growth jammed for {STALL_SWEEPS} sweeps"
            raise PlacementError(
                f"world.rbc_fraction = {fraction} cannot be reached in {vessel!r} with seed {seed} by "
                f"world.placement=packed: {why} at fraction {reached:.4f} (the smallest RBC at {lam:.3f} "
                f"of its size). Set world.rbc_fraction <= {reached:.3f}, widen the vessel, or try another world.seed"
            )
        if lam > best + 1e-3:
            best, stalled = lam, 0
        else:
            stalled += 1
            if stalled % RELOCATE_AFTER == 0:
                _relocate_laggards(vessel, rng, args, rbcs, full)
        cap = min(1.0, lam + GROWTH_LEAD)
        lagging = rbcs[:, 6] < full * (cap - LAG_TOLERANCE if cap < 1.0 else 1.0)
        _near(rbcs, lagging, reach, active)
        order = rng.permutation(n)
        noise = rng.standard_normal((n, 6))
        accepted = _sweep(*args, rbcs, full, growth, order, noise, step, step / 8.0, cap, active)
        rate = accepted / max(1, int(active.sum()))
        step = min(3.0, max(0.02, step * (1.1 if rate > 0.5 else 0.9 if rate < 0.3 else 1.0)))
        sweeps += 1
    return PackingResult(rbcs[:, :3].copy(), rbcs[:, 3:6].copy(), full, sweeps)


def _relocate_laggards(vessel: Vessel, rng: np.random.Generator, args: tuple, rbcs: np.ndarray, full: np.ndarray) -> None:
    """Move each of the :data:`RELOCATE_COUNT` smallest RBCs (relative to full size), caged
    where it is, to the first of random poses in the lumen where it fits 2 % larger (it stays
    where it was if none does)."""
    for j in np.argsort(rbcs[:, 6] / full, kind="stable")[:RELOCATE_COUNT]:
        old = rbcs[j : j + 1].copy()
        _visit(*args, old, j + 1, 2)
        rbcs[j, 6] = min(full[j], 1.02 * old[0, 6])
        candidates = np.hstack([vessel.sample_inside(rng, 1024, 0.0), random_axes(rng, 1024)])
        if _insert(*args, rbcs, j, candidates) < 0:
            rbcs[j] = old[0]
            _visit(*args, old, j + 1, 1)


def _insert_all(vessel: Vessel, rng: np.random.Generator, args: tuple, rbcs: np.ndarray, fraction: float, seed: int) -> None:
    """Random sequential addition of the reduced RBCs at poses drawn from the lumen."""
    batch = 256
    for j in range(len(rbcs)):
        for _ in range(400):  # 100 000 candidate poses
            candidates = np.hstack([vessel.sample_inside(rng, batch, 0.0), random_axes(rng, batch)])
            if _insert(*args, rbcs, j, candidates) > 0:
                break
        else:
            raise PlacementError(
                f"world.rbc_fraction = {fraction} cannot be reached in {vessel!r} with seed {seed} by "
                f"world.placement=packed: RBC {j + 1} finds no room even at {rbcs[j, 6]:.2f} of its size "
                "(is the vessel narrower than an RBC?)"
            )


def place_rbcs_packed(
    vessel: Vessel,
    fraction: float,
    seed: int,
    voxel: float = 0.4,
    max_sweeps: int = 20_000,
    **scene_kwargs: float,
) -> Scene:
    """A scene with RBCs at volume ``fraction`` of the lumen by the packed placement (module
    doc), none overlapping another or the wall; the spec is checked before any work.

    :raises PlacementError: if the growth jams (:func:`pack_rbc_arrays`)
    """
    spec = WorldSpec(vessel, fraction, seed, scene_kwargs.get("grid_fine", 0.5), voxel, placement="packed")
    packed = pack_rbc_arrays(vessel, spec.rbc_fraction, spec.seed, voxel, max_sweeps)
    return Scene(vessel, packed.centres, packed.axes, packed.scales, seed=spec.seed, spec=spec, **scene_kwargs)


@njit(cache=True)
def _overlapping_pairs(rows, origin, vox, delta, shape, pairs):
    """Pairs of RBCs whose :class:`OccupancyGrid` rasters share a voxel (bounding spheres
    first); fills ``pairs`` and returns their count."""
    n = rows.shape[0]
    count = 0
    pad_h = H_PAD_FACTOR * delta
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    a = np.empty((1, 7))
    b = np.empty((1, 7))
    for i in range(n):
        for j in range(i + 1, n):
            r_i = math.hypot(RIM_RADIUS * rows[i, 6] + delta, HALF_HEIGHT * rows[i, 6] + 1.25 * delta)
            r_j = math.hypot(RIM_RADIUS * rows[j, 6] + delta, HALF_HEIGHT * rows[j, 6] + 1.25 * delta)
            d2 = 0.0
            for d in range(3):
                d2 += (rows[i, d] - rows[j, d]) ** 2
            if d2 >= (r_i + r_j + 2 * vox) ** 2:
                continue
            for d in range(7):
                a[0, d] = rows[i, d]
                b[0, d] = rows[j, d]
            footprint_box(a, origin, vox, shape, delta, lo, hi)
            hit = False
            for ix in range(lo[0], hi[0] + 1):
                x = origin[0] + (ix + 0.5) * vox
                for iy in range(lo[1], hi[1] + 1):
                    y = origin[1] + (iy + 0.5) * vox
                    for iz in range(lo[2], hi[2] + 1):
                        z = origin[2] + (iz + 0.5) * vox
                        if rbc_contains(a, 0, x, y, z, delta, pad_h) and rbc_contains(b, 0, x, y, z, delta, pad_h):
                            hit = True
                            break
                    if hit:
                        break
                if hit:
                    break
            if hit and count < pairs.shape[0]:
                pairs[count, 0] = i
                pairs[count, 1] = j
                count += 1
    return count


def overlapping_pairs(
    vessel: Vessel, centres: np.ndarray, axes: np.ndarray, scales: np.ndarray, voxel: float = 0.4
) -> np.ndarray:
    """``(K, 2)`` index pairs of RBCs that the placement's test counts as overlapping: their
    conservative rasters on the :class:`OccupancyGrid` of ``vessel`` share a voxel. Pairwise,
    independent of the packing's label grid; a reference for tests."""
    grid = OccupancyGrid(vessel, voxel)
    rows = np.ascontiguousarray(np.column_stack([centres, axes, scales]), dtype=np.float64)
    pairs = np.zeros((max(16, len(rows)), 2), dtype=np.int64)
    shape = np.array(grid.occ.shape, dtype=np.int64)
    count = _overlapping_pairs(rows, grid.origin, grid.voxel, grid.delta, shape, pairs)
    return pairs[:count]
