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
3. sweeps in a seeded random order give each RBC a trial move (a Gaussian displacement and axis
   tilt, the moves of :mod:`~microbot_rl.world.rbc_motion`) and a trial growth by its own
   factor (grown 1.5x on success, halved on failure); growth is capped at ``(lambda_min +
   GROWTH_LEAD) s_j``, ``lambda_min`` the smallest ``sigma_j / s_j``, so the RBCs grow
   together and none is caged by full-size neighbours; the step adapts to 30-50 % acceptance;
4. while ``lambda_min`` stalls, the few smallest RBCs try random poses elsewhere in the lumen
   at 2 % more than their scale (:data:`RELOCATE_AFTER`): a caged RBC may find a larger hole;
5. it stops when every RBC has its full scale, or raises :class:`PlacementError` when
   ``lambda_min`` stalls for :data:`STALL_SWEEPS` sweeps (the packing has jammed).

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
no clearing and the shape test runs only on occupied voxels. The wall is read once through
:meth:`Vessel.outside` at every voxel centre, so any :class:`Vessel` (a network included)
works through its generic API (``outside``, ``sample_inside``, ``volume``, ``bounds``,
``slope``). The final RBCs are disjoint on a fresh :class:`OccupancyGrid`, so
:class:`~microbot_rl.world.rbc_motion.RBCMotion` moves them with its usual invariant.

Deterministic for a seed: every random number comes from ``numpy.random.default_rng(seed)``
and the compiled sweep is sequential.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from microbot_rl.errors import PlacementError, check_int
from microbot_rl.world.rbc import H_PAD_FACTOR, HALF_HEIGHT, RIM_RADIUS, random_axes, rbc_contains, rbc_volume
from microbot_rl.world.rbc_placement import OccupancyGrid, draw_scales, footprint_box
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import Vessel

#: Label of a voxel outside the padded lumen; RBC ``j`` is ``j + 1``, a free voxel 0.
WALL = 65535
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
#: Highest growth factor per trial.
MAX_GROWTH = 0.2
#: Margin (a) by which the cylinder bounding an RBC's raster is grown before a voxel column is
#: skipped: only columns that no voxel of the exact test can reach are skipped.
_COLUMN_MARGIN = 0.05


@njit(cache=True)
def _column_range(rbc, x, y, r_lim, h_lim):
    """Interval of ``t = z - c_z`` where the column through ``(x, y)`` meets the cylinder
    ``rho < r_lim, |h| < h_lim`` about RBC ``rbc`` (one packed row, ``(1, 7)``); empty: lo > hi."""
    dx = x - rbc[0, 0]
    dy = y - rbc[0, 1]
    nx, ny, nz = rbc[0, 3], rbc[0, 4], rbc[0, 5]
    a = dx * nx + dy * ny
    t_lo, t_hi = -1e30, 1e30
    if abs(nz) > 1e-9:
        t1 = (-h_lim - a) / nz
        t2 = (h_lim - a) / nz
        t_lo, t_hi = min(t1, t2), max(t1, t2)
    elif abs(a) >= h_lim:
        return 1.0, -1.0
    quad = 1.0 - nz * nz  # rho^2 = quad t^2 + lin t + const
    if quad > 1e-9:
        lin = -2.0 * a * nz
        const = dx * dx + dy * dy - a * a - r_lim * r_lim
        disc = lin * lin - 4.0 * quad * const
        if disc <= 0.0:
            return 1.0, -1.0
        sq = math.sqrt(disc)
        t_lo = max(t_lo, (-lin - sq) / (2.0 * quad))
        t_hi = min(t_hi, (-lin + sq) / (2.0 * quad))
    elif dx * dx + dy * dy >= r_lim * r_lim:
        return 1.0, -1.0
    return t_lo, t_hi


@njit(cache=True)
def _visit(labels, origin, vox, delta, rbc, me, mode):
    """The raster of RBC ``rbc`` (one packed row) on the label grid, exactly the voxels
    :class:`OccupancyGrid` marks for it (its box, its conservative test).

    mode 0: True if the raster lies in the grid and meets no label but 0 and ``me``;
    1: write ``me`` on the raster; 2: clear ``me`` from the voxels it may hold.
    """
    pad_h = H_PAD_FACTOR * delta
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    shape = np.empty(3, np.int64)
    for d in range(3):
        shape[d] = labels.shape[d]
    inside = footprint_box(rbc, origin, vox, shape, delta, lo, hi)
    if mode == 0 and not inside:
        return False
    s = rbc[0, 6]
    r_lim = RIM_RADIUS * s + delta + _COLUMN_MARGIN
    h_lim = HALF_HEIGHT * s + 1.25 * delta + _COLUMN_MARGIN  # the test reaches |h| < 1.3 s + 1.22 delta
    cz = rbc[0, 2]
    for ix in range(lo[0], hi[0] + 1):
        x = origin[0] + (ix + 0.5) * vox
        for iy in range(lo[1], hi[1] + 1):
            y = origin[1] + (iy + 0.5) * vox
            t_lo, t_hi = _column_range(rbc, x, y, r_lim, h_lim)
            if t_hi < t_lo:
                continue
            k0 = max(lo[2], int(math.floor((cz + t_lo - origin[2]) / vox - 0.5)) - 1)
            k1 = min(hi[2], int(math.ceil((cz + t_hi - origin[2]) / vox - 0.5)) + 1)
            for iz in range(k0, k1 + 1):
                label = labels[ix, iy, iz]
                if mode == 2:
                    if label == me:
                        labels[ix, iy, iz] = 0
                    continue
                if mode == 0 and (label == 0 or label == me):
                    continue
                z = origin[2] + (iz + 0.5) * vox
                if rbc_contains(rbc, 0, x, y, z, delta, pad_h):
                    if mode == 0:
                        return False
                    labels[ix, iy, iz] = me
    return True


@njit(cache=True)
def _insert(labels, origin, vox, delta, rbcs, j, candidates):
    """Place RBC ``j`` (its row holds its scale) at the first candidate pose (rows centre,
    axis) where it fits; returns the number of candidates used, or -1 if none fitted."""
    row = np.empty((1, 7))
    row[0, 6] = rbcs[j, 6]
    for k in range(candidates.shape[0]):
        for d in range(6):
            row[0, d] = candidates[k, d]
        if _visit(labels, origin, vox, delta, row, j + 1, 0):
            _visit(labels, origin, vox, delta, row, j + 1, 1)
            for d in range(6):
                rbcs[j, d] = row[0, d]
            return k + 1
    return -1


@njit(cache=True)
def _sweep(labels, origin, vox, delta, rbcs, full, growth, order, noise, step, tilt, cap):
    """One trial move and one trial growth per RBC in ``order``; ``rbcs`` and ``growth`` are
    updated in place. Returns the accepted moves."""
    trial = np.empty((1, 7))
    old = np.empty((1, 7))
    accepted = 0
    for k in range(order.shape[0]):
        j = order[k]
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
        if _visit(labels, origin, vox, delta, trial, me, 0):
            accepted += 1
            _visit(labels, origin, vox, delta, old, me, 2)
            _visit(labels, origin, vox, delta, trial, me, 1)
            for d in range(6):
                rbcs[j, d] = trial[0, d]
        grown = min(full[j], rbcs[j, 6] * (1.0 + growth[j]), cap * full[j])
        if grown > rbcs[j, 6]:
            for d in range(6):
                trial[0, d] = rbcs[j, d]
            trial[0, 6] = grown
            if _visit(labels, origin, vox, delta, trial, me, 0):
                _visit(labels, origin, vox, delta, trial, me, 1)  # the grown raster holds the old one
                rbcs[j, 6] = grown
                growth[j] = min(MAX_GROWTH, 1.5 * growth[j])
            else:
                growth[j] = max(1e-3, 0.5 * growth[j])
    return accepted


def wall_labels(vessel: Vessel, grid: OccupancyGrid) -> np.ndarray:
    """The label grid of an empty vessel: :data:`WALL` at every voxel whose centre is outside
    the lumen padded as :class:`OccupancyGrid` pads it (``vessel.outside``), else 0."""
    shape = grid.occ.shape
    labels = np.zeros(shape, dtype=np.uint16)
    ys = grid.origin[1] + (np.arange(shape[1]) + 0.5) * grid.voxel
    zs = grid.origin[2] + (np.arange(shape[2]) + 0.5) * grid.voxel
    plane = np.empty((shape[1] * shape[2], 3))
    plane[:, 1] = np.repeat(ys, shape[2])
    plane[:, 2] = np.tile(zs, shape[1])
    for ix in range(shape[0]):
        plane[:, 0] = grid.origin[0] + (ix + 0.5) * grid.voxel
        outside = vessel.outside(plane, grid.wall_pad, grid.wall_pad).reshape(shape[1], shape[2])
        labels[ix][outside] = WALL
    return labels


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
    labels = wall_labels(vessel, grid)
    del grid.occ  # the labels replace it
    args = (labels, grid.origin, grid.voxel, grid.delta)
    start = min(1.0, (START_FRACTION / fraction) ** (1 / 3)) if n else 1.0
    rbcs = np.zeros((n, 7))
    rbcs[:, 6] = start * full
    _insert_all(vessel, rng, args, rbcs, fraction, seed)
    growth = np.full(n, 0.05)
    step, stalled, best, sweeps = 1.0, 0, 0.0, 0
    while n and (lam := float(np.min(rbcs[:, 6] / full))) < 1.0:
        if sweeps >= max_sweeps or stalled >= STALL_SWEEPS:
            reached = _fraction(vessel, rbcs[:, 6])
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
        order = rng.permutation(n)
        noise = rng.standard_normal((n, 6))
        accepted = _sweep(*args, rbcs, full, growth, order, noise, step, step / 8.0, cap)
        rate = accepted / n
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
