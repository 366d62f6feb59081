"""A scene: one vessel and the red blood cells in it, with spatial grids for fast queries.

The only question the simulator and the sensor ask of the world is :func:`blocked_points`: is
this point (a robot centre, or a sensor voxel centre) inside a padded RBC or outside the padded
wall? The answer is exact, from two aligned grids:

- a fine grid (edge ``h``, default 0.5 a) marks each cell *free* (no point of it is blocked),
  *blocked* (every point is) or *mixed*, classified conservatively with Lipschitz margins;
  most queries end with one byte read, without a branch on the geometry;
- a coarse grid (edge ``m h``) lists, per cell, the RBCs whose padded shape may reach into it;
  a point in a mixed fine cell is tested analytically against those few RBCs and the wall (a
  network's wall: its cell's pieces, each through its bounding capsules first,
  :func:`~microbot_rl.world.round_cones.piece_contains`).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from microbot_rl.errors import CheckpointError, check_int, check_range
from microbot_rl.io import atomic_write
from microbot_rl.world.rbc import (
    H_PAD_FACTOR,
    bounding_radius,
    pack_rbcs,
    padded_extent,
    rbc_contains,
    rbc_volume,
)
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import FREE, Vessel, lumen_outside

#: Robot radius in units of a: the padding of every obstacle for a robot centre.
ROBOT_RADIUS = 1.0

#: Fine-cell states.
CELL_FREE, CELL_BLOCKED, CELL_MIXED = 0, 1, 2


class SceneArrays(NamedTuple):
    """Plain arrays of a scene, the argument every compiled kernel takes."""

    kind: int
    vparams: np.ndarray
    rbcs: np.ndarray  # (M, 7) packed RBCs
    origin: np.ndarray  # low corner of both grids
    inv_fine: float
    fine_dims: np.ndarray
    fine_state: np.ndarray  # (prod(fine_dims),) uint8
    ratio: int  # coarse edge / fine edge
    dims: np.ndarray  # coarse dims = fine_dims / ratio
    cell_start: np.ndarray
    cell_items: np.ndarray


@njit(cache=True, fastmath=True)
def blocked_points(sa: SceneArrays, pts: np.ndarray, out: np.ndarray) -> None:
    """``out[i]``: would a robot centre at ``pts[i]`` be inside an obstacle?

    The one implementation of the test; kernels call it on a batch of points. (Handing numba a
    tuple of arrays, or even ten arrays, per *point* costs several times the test itself:
    measured 17-85 ns against 7 ns a point written in the loop.)
    """
    kind, vp, rbcs, origin, inv, fdims, fstate, ratio, dims, start, items = sa
    for i in range(pts.shape[0]):
        x, y, z = pts[i, 0], pts[i, 1], pts[i, 2]
        fx = (x - origin[0]) * inv
        fy = (y - origin[1]) * inv
        fz = (z - origin[2]) * inv
        if fx < 0.0 or fy < 0.0 or fz < 0.0 or fx >= fdims[0] or fy >= fdims[1] or fz >= fdims[2]:
            out[i] = lumen_outside(kind, vp, x, y, z, ROBOT_RADIUS, 0.0)
            continue
        ix, iy, iz = int(fx), int(fy), int(fz)
        state = fstate[(ix * fdims[1] + iy) * fdims[2] + iz]
        if state != CELL_MIXED:
            out[i] = state == CELL_BLOCKED
            continue
        hit = lumen_outside(kind, vp, x, y, z, ROBOT_RADIUS, 0.0)
        if not hit:
            c = ((ix // ratio) * dims[1] + iy // ratio) * dims[2] + iz // ratio
            for k in range(start[c], start[c + 1]):
                if rbc_contains(rbcs, items[k], x, y, z, ROBOT_RADIUS, ROBOT_RADIUS):
                    hit = True
                    break
        out[i] = hit


@njit(cache=True)
def _fill_grid(rbcs, origin, cell, dims, count_only, cell_start, cell_items):
    """Visit every (cell, RBC) pair whose padded RBC may reach the cell: count or fill."""
    centres = rbcs[:, :3]
    axes = rbcs[:, 3:6]
    scales = rbcs[:, 6]
    half_diag = 0.5 * math.sqrt(3.0) * cell
    fill = cell_start.copy()
    for j in range(centres.shape[0]):
        r_pad, h_pad = padded_extent(scales[j], ROBOT_RADIUS)
        r_lim = r_pad + half_diag
        h_lim = h_pad + half_diag
        lo = np.empty(3, np.int64)
        hi = np.empty(3, np.int64)
        for d in range(3):
            ext = r_lim * math.sqrt(max(0.0, 1.0 - axes[j, d] ** 2)) + h_lim * abs(axes[j, d])
            lo[d] = max(0, int(math.floor((centres[j, d] - ext - origin[d]) / cell)))
            hi[d] = min(dims[d] - 1, int(math.floor((centres[j, d] + ext - origin[d]) / cell)))
        for ix in range(lo[0], hi[0] + 1):
            for iy in range(lo[1], hi[1] + 1):
                for iz in range(lo[2], hi[2] + 1):
                    dx = origin[0] + (ix + 0.5) * cell - centres[j, 0]
                    dy = origin[1] + (iy + 0.5) * cell - centres[j, 1]
                    dz = origin[2] + (iz + 0.5) * cell - centres[j, 2]
                    h = dx * axes[j, 0] + dy * axes[j, 1] + dz * axes[j, 2]
                    rho2 = dx * dx + dy * dy + dz * dz - h * h
                    if abs(h) >= h_lim or rho2 >= r_lim * r_lim:
                        continue
                    c = (ix * dims[1] + iy) * dims[2] + iz
                    if count_only:
                        cell_start[c + 1] += 1
                    else:
                        cell_items[fill[c]] = j
                        fill[c] += 1


@njit(cache=True)
def _cell_state(kind, vparams, r, rw, rh, rbcs, x, y, z, cell_start, cell_items, c, rbcs_mixed):
    """State of the fine cell of centre ``(x, y, z)`` and half-diagonal ``r`` in coarse cell ``c``.

    A fine cell is free (blocked) if its centre is free (blocked) with the padding grown (shrunk)
    by ``r`` for the RBCs (``rh = H_PAD_FACTOR r`` on ``h``) and by ``rw = r (1 + slope)`` for the
    wall; every point of the cell then answers the same. ``rbcs_mixed``: a cell that the wall does
    not block is mixed, whatever RBCs come and go (the exact test answers it)."""
    if lumen_outside(kind, vparams, x, y, z, ROBOT_RADIUS - rw, -r):
        return CELL_BLOCKED
    st = CELL_FREE
    if lumen_outside(kind, vparams, x, y, z, ROBOT_RADIUS + rw, r):
        st = CELL_MIXED
    if rbcs_mixed:
        return CELL_MIXED
    for k in range(cell_start[c], cell_start[c + 1]):
        j = cell_items[k]
        if rbc_contains(rbcs, j, x, y, z, ROBOT_RADIUS - r, ROBOT_RADIUS - rh):
            return CELL_BLOCKED
        if rbc_contains(rbcs, j, x, y, z, ROBOT_RADIUS + r, ROBOT_RADIUS + rh):
            st = CELL_MIXED
    return st


@njit(cache=True, parallel=True)
def _classify(
    kind,
    vparams,
    slope,
    rbcs,
    origin,
    h,
    fine_dims,
    ratio,
    dims,
    cell_start,
    cell_items,
    lo,
    hi,
    state,
):
    """Classify the fine cells of the index box ``[lo, hi)``: free, blocked or mixed (:func:`_cell_state`)."""
    r = 0.5 * math.sqrt(3.0) * h
    rw = r * (1.0 + slope)
    rh = H_PAD_FACTOR * r
    for ix in prange(lo[0], hi[0]):
        x = origin[0] + (ix + 0.5) * h
        for iy in range(lo[1], hi[1]):
            y = origin[1] + (iy + 0.5) * h
            for iz in range(lo[2], hi[2]):
                z = origin[2] + (iz + 0.5) * h
                c = ((ix // ratio) * dims[1] + iy // ratio) * dims[2] + iz // ratio
                state[(ix * fine_dims[1] + iy) * fine_dims[2] + iz] = _cell_state(
                    kind, vparams, r, rw, rh, rbcs, x, y, z, cell_start, cell_items, c, False
                )


@njit(cache=True, parallel=True)
def _classify_coarse(
    kind, vparams, slope, rbcs, origin, h, fine_dims, ratio, dims, cell_start, cell_items, cells, rbcs_mixed, state
):
    """Classify the fine cells of the coarse cells ``cells`` (flat indices) by :func:`_cell_state`."""
    r = 0.5 * math.sqrt(3.0) * h
    rw = r * (1.0 + slope)
    rh = H_PAD_FACTOR * r
    for n in prange(cells.shape[0]):
        c = cells[n]
        cx = c // (dims[1] * dims[2])
        cy = (c // dims[2]) % dims[1]
        cz = c % dims[2]
        for ix in range(cx * ratio, min((cx + 1) * ratio, fine_dims[0])):
            x = origin[0] + (ix + 0.5) * h
            for iy in range(cy * ratio, min((cy + 1) * ratio, fine_dims[1])):
                y = origin[1] + (iy + 0.5) * h
                for iz in range(cz * ratio, min((cz + 1) * ratio, fine_dims[2])):
                    z = origin[2] + (iz + 0.5) * h
                    state[(ix * fine_dims[1] + iy) * fine_dims[2] + iz] = _cell_state(
                        kind, vparams, r, rw, rh, rbcs, x, y, z, cell_start, cell_items, c, rbcs_mixed
                    )


@njit(cache=True)
def _newly_listed(start, banded):
    """Coarse cells that list an RBC and are not yet in the mixed band; marks them in ``banded``."""
    n = start.shape[0] - 1
    out = np.empty(n, np.int64)
    k = 0
    for c in range(n):
        if start[c + 1] > start[c] and not banded[c]:
            banded[c] = True
            out[k] = c
            k += 1
    return out[:k]


def coarse_lists(rbcs: np.ndarray, origin: np.ndarray, cell: float, dims: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The coarse grid's ``(cell_start, cell_items)``: per cell, the RBCs whose padded shape may reach it."""
    start = np.zeros(int(np.prod(dims)) + 1, dtype=np.int64)
    _fill_grid(rbcs, origin, cell, dims, True, start, np.zeros(0, dtype=np.int32))
    start = np.cumsum(start)
    items = np.empty(int(start[-1]), dtype=np.int32)
    _fill_grid(rbcs, origin, cell, dims, False, start, items)
    return start, items


def build_arrays(
    vessel: Vessel,
    centres: np.ndarray,
    axes: np.ndarray,
    scales: np.ndarray,
    fine: float = 0.5,
    ratio: int = 4,
) -> SceneArrays:
    """Build both grids over the lumen's box and the RBCs' padded bounding spheres."""
    rbcs = pack_rbcs(centres, axes, scales)
    cell = fine * ratio
    boxes = [] if vessel.kind == FREE else [np.stack(vessel.bounds())]
    if len(rbcs):
        reach = bounding_radius(rbcs[:, 6], ROBOT_RADIUS)[:, None]
        boxes.append(np.stack([(rbcs[:, :3] - reach).min(axis=0), (rbcs[:, :3] + reach).max(axis=0)]))
    if boxes:
        low = np.min([b[0] for b in boxes], axis=0) - cell
        high = np.max([b[1] for b in boxes], axis=0) + cell
    else:
        low, high = np.zeros(3), np.full(3, cell)
    dims = np.maximum(np.ceil((high - low) / cell).astype(np.int64), 1)
    start, items = coarse_lists(rbcs, low, cell, dims)
    fine_dims = dims * ratio
    state = np.empty(int(np.prod(fine_dims)), dtype=np.uint8)
    vparams = np.ascontiguousarray(vessel.params, dtype=np.float64)
    _classify(
        vessel.kind,
        vparams,
        vessel.slope(),
        rbcs,
        low,
        fine,
        fine_dims,
        ratio,
        dims,
        start,
        items,
        np.zeros(3, np.int64),
        fine_dims,
        state,
    )
    return SceneArrays(
        vessel.kind,
        vparams,
        rbcs,
        low.astype(np.float64),
        1.0 / fine,
        fine_dims,
        state,
        ratio,
        dims,
        start,
        items,
    )


class Scene:
    """A vessel with red blood cells.

    :param vessel: the lumen
    :param centres: RBC centres, shape ``(M, 3)`` (a)
    :param axes: RBC unit symmetry axes, shape ``(M, 3)``
    :param scales: RBC scales ``s``, shape ``(M,)`` (diameter ``8 s`` a)
    :param seed: seed the RBCs were placed with (None for hand-built scenes)
    :param spec: the world spec the scene was built from (None for hand-built scenes); it names
        the map file
    :param grid_fine: edge of the fine grid's cells (a); a speed/memory knob (``1 / h^3`` bytes
        per a^3 of lumen), never a change of the answer
    :param grid_ratio: coarse cell edge in fine cells
    """

    def __init__(
        self,
        vessel: Vessel,
        centres: np.ndarray | None = None,
        axes: np.ndarray | None = None,
        scales: np.ndarray | None = None,
        seed: int | None = None,
        grid_fine: float = 0.5,
        grid_ratio: int = 4,
        spec: WorldSpec | None = None,
    ) -> None:
        self.vessel = vessel
        self.spec = spec
        self.centres = np.zeros((0, 3)) if centres is None else np.asarray(centres, float)
        self.axes = np.zeros((0, 3)) if axes is None else np.asarray(axes, float)
        self.scales = np.zeros(0) if scales is None else np.asarray(scales, float)
        if not (len(self.centres) == len(self.axes) == len(self.scales)):
            raise ValueError("centres, axes and scales must have the same length")
        if len(self.axes):
            self.axes = self.axes / np.linalg.norm(self.axes, axis=1, keepdims=True)
        self.seed = seed
        self.grid_fine = check_range("world.grid_fine", grid_fine, 0.1, 10.0)
        self.grid_ratio = check_int("Scene: grid_ratio", grid_ratio, 1, 64, argument=True)
        #: which placement code placed the RBCs (``world.maps.placement_tag``), kept in the file
        self.placed_by: str | None = None
        self.refresh()

    @property
    def n_rbc(self) -> int:
        return len(self.scales)

    def rbc_fraction(self) -> float:
        """Sum of RBC volumes over the lumen volume."""
        return float(np.sum(rbc_volume(self.scales)) / self.vessel.volume())

    def refresh(self) -> None:
        """Rebuild both grids from scratch (after RBCs were added, removed or moved)."""
        self.arrays = build_arrays(self.vessel, self.centres, self.axes, self.scales, self.grid_fine, self.grid_ratio)
        self._banded: np.ndarray | None = None  # coarse cells whose fine cells are kept mixed

    def update_moved(self) -> None:
        """Bring both grids up to date after ``centres`` and ``axes`` changed in place, without a
        rebuild. The coarse lists are made afresh from the new poses, as :meth:`refresh` makes
        them (``O(RBCs)``). The fine grid changes only where an RBC list reaches a coarse cell for
        the first time: the cell joins a *mixed band* whose fine cells are mixed wherever the wall
        does not block them (answered by the exact test), and stays in it until :meth:`refresh`,
        so RBCs moving every step cost no fine-cell work once the band holds the lumen they
        sweep (the first call also converts the placed RBCs' cells). Answers equal a rebuild's,
        exactly. The RBCs must stay inside the grids (in a vessel they do: the grids hold its lumen)."""
        sa = self.arrays
        rbcs = pack_rbcs(self.centres, self.axes, self.scales)
        start, items = coarse_lists(rbcs, sa.origin, self.grid_fine * sa.ratio, sa.dims)
        if self._banded is None:
            # the placed RBCs' cells, classified against them, join the band with the new ones
            self._banded = np.zeros(len(start) - 1, dtype=np.bool_)
            stale = _newly_listed(sa.cell_start, self._banded)
        else:
            stale = np.zeros(0, np.int64)
        self.arrays = sa._replace(rbcs=rbcs, cell_start=start, cell_items=items)
        self.reclassify(np.concatenate([stale, _newly_listed(start, self._banded)]), rbcs_mixed=True)

    def reclassify(self, coarse_cells: np.ndarray, rbcs_mixed: bool = False) -> None:
        """Classify anew the fine cells of the given coarse cells (flat indices) from the current
        RBCs and lists: the one place where fine cells change after a build. ``rbcs_mixed``: a
        cell that the wall does not block is mixed (the mixed band of :meth:`update_moved`)."""
        sa = self.arrays
        cells = np.ascontiguousarray(coarse_cells, dtype=np.int64)
        if len(cells) == 0:
            return
        _classify_coarse(
            sa.kind,
            sa.vparams,
            self.vessel.slope(),
            sa.rbcs,
            sa.origin,
            self.grid_fine,
            sa.fine_dims,
            sa.ratio,
            sa.dims,
            sa.cell_start,
            sa.cell_items,
            cells,
            bool(rbcs_mixed),
            sa.fine_state,
        )

    def blocked(self, points: np.ndarray) -> np.ndarray:
        """Boolean array: which robot-centre ``points`` (shape ``(..., 3)``) are inside an
        obstacle (a padded RBC, or outside the padded wall)."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
        out = np.empty(pts.shape[0], dtype=np.bool_)
        blocked_points(self.arrays, pts, out)
        return out.reshape(np.shape(points)[:-1])

    def name(self) -> str:
        """File-name stem: its spec's name (derived from every field of the spec); a hand-built
        scene without a spec is named by its vessel and a hash of its RBCs."""
        if self.spec is not None:
            return self.spec.name
        return f"{self.vessel.label()}_cells{self.n_rbc}_{self.rbc_digest()[:8]}"

    def rbc_digest(self) -> str:
        """A hash of the RBCs (centres, axes, scales, to 1e-9 a: a saved and reloaded scene has
        the same), for caches of results computed on this map."""
        values = np.concatenate([self.centres.ravel(), self.axes.ravel(), self.scales])
        return hashlib.sha256(np.round(values, 9).tobytes()).hexdigest()[:16]

    def save(self, directory: str | os.PathLike) -> Path:
        """Write the scene atomically to ``<directory>/<name>.npz`` and return that path."""
        path = Path(directory) / f"{self.name()}.npz"
        meta = {
            "vessel": self.vessel.to_dict(),
            "seed": self.seed,
            "grid_fine": self.grid_fine,
            "grid_ratio": self.grid_ratio,
            "spec": None if self.spec is None else self.spec.to_dict(),
            "placed_by": self.placed_by,
        }

        def write(tmp: Path) -> None:
            with open(tmp, "wb") as f:
                np.savez(
                    f,
                    centres=self.centres,
                    axes=self.axes,
                    scales=self.scales,
                    meta=np.array(json.dumps(meta)),
                )

        return atomic_write(path, write)

    @classmethod
    def load(cls, path: str | os.PathLike) -> Scene:
        """Read a scene written by :meth:`save`."""
        path = Path(path)
        if not path.is_file():
            raise CheckpointError(f"scene file {path} does not exist")
        try:
            with np.load(path, allow_pickle=False) as d:
                meta = json.loads(str(d["meta"]))
                centres, axes, scales = d["centres"], d["axes"], d["scales"]
            vessel = Vessel.from_dict(meta["vessel"])
            spec = WorldSpec.from_dict(meta["spec"]) if meta.get("spec") else None
        except Exception as e:
            raise CheckpointError(f"scene file {path} is corrupt or not a scene: {e}") from e
        scene = cls(vessel, centres, axes, scales, meta["seed"], meta["grid_fine"], meta["grid_ratio"], spec=spec)
        scene.placed_by = meta.get("placed_by")
        return scene
