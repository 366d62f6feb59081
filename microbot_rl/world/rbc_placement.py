"""Placing red blood cells at a volume fraction, with no two overlapping.

Random sequential addition on an occupancy grid: each RBC is rasterised *conservatively*
(every voxel whose centre lies within half a voxel diagonal ``delta`` of the RBC is marked), so
two RBCs whose marked voxels are disjoint cannot overlap, exactly, at any grid resolution.
An RBC must also lie inside the lumen. The grid costs ``1 byte / voxel^3``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from microbot_rl.errors import PlacementError, check_int, check_range
from microbot_rl.world.rbc import (
    H_PAD_FACTOR,
    SCALE_MAX,
    SCALE_MIN,
    pack_rbcs,
    padded_extent,
    random_axes,
    rbc_contains,
    rbc_volume,
)
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import Vessel, lumen_outside


@njit(cache=True)
def footprint_box(rbc, origin, vox, shape, delta, lo, hi):
    """The voxel index box ``[lo, hi]`` (filled in, clipped to the grid ``shape``) that holds one
    conservatively dilated RBC (``rbc``: one packed row, ``(1, 7)``); returns whether the
    unclipped box lay inside the grid. Shared by every kernel that rasterises an RBC."""
    centre = rbc[0, :3]
    axis = rbc[0, 3:6]
    r_lim, h_pad = padded_extent(rbc[0, 6], delta)
    h_lim = h_pad + 1e-9
    inside = True
    for d in range(3):
        ext = r_lim * math.sqrt(max(0.0, 1.0 - axis[d] ** 2)) + h_lim * abs(axis[d])
        lo[d] = int(math.floor((centre[d] - ext - origin[d]) / vox - 0.5))
        hi[d] = int(math.ceil((centre[d] + ext - origin[d]) / vox - 0.5))
        if lo[d] < 0 or hi[d] >= shape[d]:
            inside = False
        lo[d] = max(lo[d], 0)
        hi[d] = min(hi[d], shape[d] - 1)
    return inside


@njit(cache=True)
def _footprint(occ, origin, vox, kind, vp, wall_pad, rbc, delta, mode):
    """Visit the voxels of one conservatively dilated RBC (``rbc``: one packed row, ``(1, 7)``).

    mode 0: return True if all are free and inside the lumen; 1: mark them; 2: clear them.
    """
    pad_h = H_PAD_FACTOR * delta
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    inside = footprint_box(rbc, origin, vox, occ.shape, delta, lo, hi)
    if mode == 0 and not inside:
        return False
    for ix in range(lo[0], hi[0] + 1):
        x = origin[0] + (ix + 0.5) * vox
        for iy in range(lo[1], hi[1] + 1):
            y = origin[1] + (iy + 0.5) * vox
            for iz in range(lo[2], hi[2] + 1):
                z = origin[2] + (iz + 0.5) * vox
                if not rbc_contains(rbc, 0, x, y, z, delta, pad_h):
                    continue
                if mode == 0:
                    if occ[ix, iy, iz] or lumen_outside(kind, vp, x, y, z, wall_pad, wall_pad):
                        return False
                elif mode == 1:
                    occ[ix, iy, iz] = 1
                else:
                    occ[ix, iy, iz] = 0
    return True


@njit(cache=True)
def _place_sequential(
    occ,
    origin,
    vox,
    kind,
    vp,
    wall_pad,
    delta,
    lo,
    hi,
    scales,
    axes_pool,
    unif_pool,
    centres,
    axes,
    max_attempts,
):
    """Place RBCs one by one at uniform random positions; returns (#placed, #attempts). Gives
    up as soon as one RBC finds no room in ``max_attempts`` tries: the packing has jammed."""
    n_pool = unif_pool.shape[0]
    rbc = np.empty((1, 7))
    k = 0
    attempts = 0
    for j in range(scales.shape[0]):
        placed = False
        tries = 0
        while tries < max_attempts:
            u = unif_pool[k % n_pool]
            k += 1
            attempts += 1
            tries += 1
            for d in range(3):
                rbc[0, d] = lo[d] + u[d] * (hi[d] - lo[d])
                rbc[0, 3 + d] = axes_pool[k % n_pool, d]
            rbc[0, 6] = scales[j]
            if lumen_outside(kind, vp, rbc[0, 0], rbc[0, 1], rbc[0, 2], 0.0, 0.0):
                continue
            ix = int((rbc[0, 0] - origin[0]) / vox)
            iy = int((rbc[0, 1] - origin[1]) / vox)
            iz = int((rbc[0, 2] - origin[2]) / vox)
            if occ[ix, iy, iz]:
                continue
            if _footprint(occ, origin, vox, kind, vp, wall_pad, rbc, delta, 0):
                _footprint(occ, origin, vox, kind, vp, wall_pad, rbc, delta, 1)
                centres[j] = rbc[0, :3]
                axes[j] = rbc[0, 3:6]
                placed = True
                break
        if not placed:
            return j, attempts
    return scales.shape[0], attempts


def draw_scales(rng: np.random.Generator, target_volume: float) -> np.ndarray:
    """Scales ``s ~ U[1.5, 2]`` until their volumes add up to ``target_volume``; the last RBC's
    scale is chosen to land on the target where ``[1.5, 2]`` allows it, so the achieved fraction
    misses by at most half the smallest RBC's volume."""
    v_min, v_max = rbc_volume(SCALE_MIN), rbc_volume(SCALE_MAX)
    scales: list[float] = []
    remaining = target_volume
    while remaining > 0:
        if remaining > v_max:
            s = rng.uniform(SCALE_MIN, SCALE_MAX)
        elif remaining >= v_min:
            s = (remaining / rbc_volume(1.0)) ** (1 / 3)
        elif remaining > v_min / 2:
            s = SCALE_MIN
        else:
            break
        scales.append(float(s))
        remaining -= float(rbc_volume(s))
    return np.array(scales)


class OccupancyGrid:
    """Conservative rasterisation of non-overlapping RBCs in a vessel.

    :param vessel: the lumen
    :param voxel: voxel edge in a; finer packs closer to the true shapes (the excluded shell is
        ``sqrt(3) / 2 * voxel`` thick) at ``1 / voxel^3`` bytes per a^3
    """

    def __init__(self, vessel: Vessel, voxel: float = 0.4) -> None:
        self.vessel = vessel
        self.voxel = check_range("world.placement_voxel", voxel, 0.05, 2.0)
        self.delta = 0.5 * math.sqrt(3.0) * self.voxel
        self.wall_pad = self.delta * (1.0 + vessel.slope())
        low, high = vessel.bounds()
        self.origin = low - 2 * self.voxel
        shape = np.ceil((high - low) / self.voxel).astype(np.int64) + 4
        self.occ = np.zeros(tuple(int(n) for n in shape), dtype=np.uint8)

    def _call(self, centre, axis, scale, mode: int) -> bool:
        return _footprint(
            self.occ,
            self.origin,
            self.voxel,
            self.vessel.kind,
            self.vessel.params,
            self.wall_pad,
            pack_rbcs(centre, axis, scale),
            self.delta,
            mode,
        )

    def fits(self, centre: np.ndarray, axis: np.ndarray, scale: float) -> bool:
        """True if the RBC would overlap no marked RBC and lie inside the lumen."""
        return self._call(centre, axis, scale, 0)

    def mark(self, centre: np.ndarray, axis: np.ndarray, scale: float) -> None:
        self._call(centre, axis, scale, 1)

    def clear(self, centre: np.ndarray, axis: np.ndarray, scale: float) -> None:
        self._call(centre, axis, scale, 2)


def place_rbcs(
    vessel: Vessel,
    fraction: float,
    seed: int,
    voxel: float = 0.4,
    max_attempts_per_rbc: int = 100_000,
    **scene_kwargs: float,
) -> Scene:
    """A scene with RBCs at volume ``fraction`` of the lumen, none overlapping another or the wall.

    :raises PlacementError: if the fraction cannot be reached (the vessel is too narrow for an
        RBC, or random sequential addition jams first)
    """
    spec = WorldSpec(vessel, fraction, seed, scene_kwargs.get("grid_fine", 0.5), voxel)
    fraction, seed = spec.rbc_fraction, spec.seed
    check_int("place_rbcs: max_attempts_per_rbc", max_attempts_per_rbc, 1, argument=True)
    rng = np.random.default_rng(seed)
    scales = draw_scales(rng, fraction * vessel.volume())
    n = len(scales)
    grid = OccupancyGrid(vessel, voxel)
    # Larger RBCs first: they jam first, and the small ones fill the gaps.
    scales = np.sort(scales)[::-1].copy()
    lo, hi = vessel.bounds()
    pool = max(4096, 64 * n)
    centres = np.zeros((n, 3))
    axes = np.zeros((n, 3))
    placed, _ = _place_sequential(
        grid.occ,
        grid.origin,
        grid.voxel,
        vessel.kind,
        vessel.params,
        grid.wall_pad,
        grid.delta,
        lo,
        hi,
        scales,
        random_axes(rng, pool),
        rng.random((pool, 3)),
        centres,
        axes,
        max_attempts_per_rbc,
    )
    if placed < n:
        reached = float(rbc_volume(scales[:placed]).sum() / vessel.volume())
        raise PlacementError(
            f"world.rbc_fraction = {fraction} cannot be reached in {vessel!r} with seed {seed}: "
            f"random sequential addition jammed at fraction {reached:.4f} ({placed} of {n} "
            f"RBCs; RBC {placed + 1} found no room in {max_attempts_per_rbc} tries). Set "
            f"world.rbc_fraction <= {reached:.3f}, widen the vessel, or try another world.seed"
        )
    return Scene(vessel, centres, axes, scales, seed=seed, spec=spec, **scene_kwargs)
