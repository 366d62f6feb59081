"""Monte Carlo motion of placed red blood cells, never overlapping each other, walls or robots.

The paper's results keep the RBCs still (``world.rbc_motion.enabled = false``, the default):
next to a self-propelled robot they barely move. :class:`RBCMotionParams` (``world.rbc_motion``)
turns on their Brownian motion as Monte Carlo moves. Its defaults are Stokes-Einstein for the
sphere of an RBC's mean volume (radius ``r = 5.1 a``: ``s ~ U[1.5, 2]``, ``V = 104 s^3 a^3``) in
the robot's fluid, so in the robot's units ``D = D_t a / r = 0.26 a^2/tau`` and
``D_r = D_r,robot (a / r)^3 = 0.0074 / tau``. An RBC is tried with probability
``2 D t_c / step^2`` per control step (a Gaussian displacement of ``step`` per axis and an axis
tilt of ``step sqrt(D_r / D)``), which gives it the diffusion ``D`` where it is free to move;
rejected moves slow it down where it is crowded.

Only RBCs within ``active_radius`` of a robot are tried: the others can neither touch a robot
nor enter its sensor during the step, and a frozen RBC is as random a sample of the placement
as a diffused one, so freezing them changes nothing a robot can tell while it saves most of the
grid updates.

``world.rbc_motion.mode = flow`` (``world/rbc_motion=flow``) instead carries every RBC with the
vessel's Hagen-Poiseuille flow (:class:`~microbot_rl.world.rbc_flow.RBCFlowMotion`): along its
segment at the flow speed of its centre, through junctions by the flux-weighted rule, out at an
outlet and back in at an inlet, under the same no-overlap invariant.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from microbot_rl.errors import ConfigError, check_int, check_range
from microbot_rl.world.flow import FlowParams, VelocityField
from microbot_rl.world.rbc import (
    H_PAD_FACTOR,
    bounding_radius,
    pack_rbcs,
    padded_extent,
    rbc_contains,
    rbcs_contain,
)
from microbot_rl.world.rbc_flow import RBCFlowMotion, flow_segments
from microbot_rl.world.rbc_placement import OccupancyGrid, footprint_box
from microbot_rl.world.scene import CELL_MIXED, ROBOT_RADIUS, Scene, SceneArrays
from microbot_rl.world.vessel import FREE, lumen_outside

#: How far (a) an RBC may drift from where the coarse lists last placed it before they are
#: rebuilt: the lists hold every RBC whose bounding sphere grown by this may reach a coarse
#: cell, so a move needs no list update, only the mixed marking of the fine cells it may reach.
LIST_SKIN = 4.0


@njit(cache=True)
def _sphere_lists(centres, radius, origin, cell, dims, count_only, start, items):
    """Visit every (coarse cell, RBC ``j``) pair whose cell centre lies within ``radius[j]`` of
    centre ``j``: count them (``start[c + 1] += 1``) or fill ``items``."""
    fill = start.copy()
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    for j in range(centres.shape[0]):
        r = radius[j]
        for d in range(3):
            lo[d] = max(0, int(math.floor((centres[j, d] - r - origin[d]) / cell)))
            hi[d] = min(dims[d] - 1, int(math.floor((centres[j, d] + r - origin[d]) / cell)))
        for ix in range(lo[0], hi[0] + 1):
            dx = origin[0] + (ix + 0.5) * cell - centres[j, 0]
            for iy in range(lo[1], hi[1] + 1):
                dy = origin[1] + (iy + 0.5) * cell - centres[j, 1]
                for iz in range(lo[2], hi[2] + 1):
                    dz = origin[2] + (iz + 0.5) * cell - centres[j, 2]
                    if dx * dx + dy * dy + dz * dz >= r * r:
                        continue
                    c = (ix * dims[1] + iy) * dims[2] + iz
                    if count_only:
                        start[c + 1] += 1
                    else:
                        items[fill[c]] = j
                        fill[c] += 1


@njit(cache=True)
def _raster(shape, origin, vox, kind, vp, wall_pad, rbc, delta, out):
    """The voxels :class:`OccupancyGrid` marks for one RBC (``rbc``: one packed row, ``(1, 7)``;
    the same conservative raster, by the same arithmetic as
    :func:`~microbot_rl.world.rbc_placement._footprint`) as flat indices into ``out``; returns
    ``(count, inside)``, ``inside`` False if a voxel lies outside the padded lumen or the grid.
    One pass where clear, fit and mark take three."""
    pad_h = H_PAD_FACTOR * delta
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    inside = footprint_box(rbc, origin, vox, shape, delta, lo, hi)
    n = 0
    for ix in range(lo[0], hi[0] + 1):
        x = origin[0] + (ix + 0.5) * vox
        for iy in range(lo[1], hi[1] + 1):
            y = origin[1] + (iy + 0.5) * vox
            for iz in range(lo[2], hi[2] + 1):
                z = origin[2] + (iz + 0.5) * vox
                if not rbc_contains(rbc, 0, x, y, z, delta, pad_h):
                    continue
                if inside and lumen_outside(kind, vp, x, y, z, wall_pad, wall_pad):
                    inside = False
                out[n] = (ix * shape[1] + iy) * shape[2] + iz
                n += 1
    return n, inside


def fresh_copy(scene: Scene) -> Scene:
    """A copy of ``scene`` that shares no mutable array with it: moving the copy's RBCs leaves
    the placed map as it was (each episode or rollout starts from the placed map)."""
    run = copy.copy(scene)
    run.centres, run.axes, run.scales = scene.centres.copy(), scene.axes.copy(), scene.scales.copy()
    run.arrays = SceneArrays(*(a.copy() if isinstance(a, np.ndarray) else a for a in scene.arrays))
    return run


class RBCMotion:
    """Monte Carlo moves of the RBCs of a scene (the authors' optional moving RBCs).

    Each move displaces one RBC by a Gaussian step and tilts its axis; it is accepted only if
    the RBC's conservative raster still overlaps no other RBC's and stays in the lumen (the
    invariant of :mod:`microbot_rl.world.rbc_placement`) and no robot centre is inside its
    padded shape. The scene's grids follow in place and :meth:`Scene.blocked` stays exact: the
    coarse lists are rebuilt once to hold every RBC within :data:`LIST_SKIN` of reaching a
    coarse cell (again whenever an RBC drifts farther than that), and the fine cells a moved
    RBC may have reached, before or after the move, are marked mixed (answered by the exact
    test). Rebuilding the fine grid at every move would cost ~100 times more.

    :param scene: the scene to move (modified in place)
    :param step: standard deviation of a trial displacement per axis (a)
    :param tilt: standard deviation of a trial axis tilt (rad)
    :param moves_per_step: trial moves per control step (when ``move_rate`` is None)
    :param voxel: edge of the occupancy grid (a); the spec's ``placement_voxel``
    :param move_rate: if given, trial moves per eligible RBC per control step: their number
        is drawn from a Poisson law each sweep
    :param active_radius: only RBCs whose centre lies within this distance (a) of a robot are
        tried; None: every RBC
    """

    def __init__(
        self,
        scene: Scene,
        step: float = 0.2,
        tilt: float = 0.05,
        moves_per_step: int = 16,
        voxel: float = 0.4,
        move_rate: float | None = None,
        active_radius: float | None = None,
    ) -> None:
        self.scene = scene
        self.step = check_range("RBCMotion: step", step, 0.0, argument=True)
        self.tilt = check_range("RBCMotion: tilt", tilt, 0.0, argument=True)
        self.moves_per_step = check_int("RBCMotion: moves_per_step", moves_per_step, 0, argument=True)
        self.move_rate = None if move_rate is None else check_range("RBCMotion: move_rate", move_rate, 0.0, argument=True)
        self.active_radius = (
            None if active_radius is None else check_range("RBCMotion: active_radius", active_radius, 0.0, argument=True)
        )
        self.grid = OccupancyGrid(scene.vessel, voxel)
        for c, a, s in zip(scene.centres, scene.axes, scene.scales, strict=True):
            self.grid.mark(c, a, s)
        self._listed_at = np.zeros((0, 3))
        if scene.n_rbc:
            self._relist()
        self._voxels: dict[int, np.ndarray] = {}  # each moved RBC's marked voxels
        self._box = np.empty(0, dtype=np.int64)

    def _raster(self, centre: np.ndarray, axis: np.ndarray, scale: float) -> tuple:
        """Flat indices of the voxels the grid marks for the RBC, and whether it fits the
        lumen and the grid."""
        g = self.grid
        # The raster's box: its half-extent per axis is at most the dilated RBC's bounding radius.
        side = 2 * math.ceil(math.hypot(*padded_extent(scale, g.delta)) / g.voxel)
        if len(self._box) < (side + 3) ** 3:
            self._box = np.empty((side + 3) ** 3, dtype=np.int64)
        n, inside = _raster(
            np.array(g.occ.shape, dtype=np.int64),
            g.origin,
            g.voxel,
            g.vessel.kind,
            g.vessel.params,
            g.wall_pad,
            pack_rbcs(centre, axis, scale),
            g.delta,
            self._box,
        )
        return self._box[:n].copy(), bool(inside)

    def _relist(self) -> None:
        """Coarse lists with every RBC that may reach a coarse cell while it stays within
        :data:`LIST_SKIN` of where it is now; the RBCs' rows copied so moves write them."""
        sc = self.scene
        sa = sc.arrays
        cell = sc.grid_fine * sa.ratio
        radius = bounding_radius(sc.scales, ROBOT_RADIUS) + LIST_SKIN + 0.5 * math.sqrt(3.0) * cell
        centres = np.ascontiguousarray(sc.centres)
        start = np.zeros_like(sa.cell_start)
        _sphere_lists(centres, radius, sa.origin, cell, sa.dims, True, start, sa.cell_items[:0])
        start = np.cumsum(start)
        items = np.empty(int(start[-1]), dtype=np.int32)
        _sphere_lists(centres, radius, sa.origin, cell, sa.dims, False, start, items)
        rbcs = pack_rbcs(sc.centres, sc.axes, sc.scales)
        sc.arrays = sa._replace(rbcs=rbcs, cell_start=start, cell_items=items)
        self._listed_at = sc.centres.copy()

    def _eligible(self, robots: np.ndarray) -> np.ndarray:
        """Indices of the RBCs a sweep may try."""
        sc = self.scene
        if self.active_radius is None:
            return np.arange(sc.n_rbc)
        d2 = ((sc.centres[:, None, :] - robots[None, :, :]) ** 2).sum(axis=2).min(axis=1)
        return np.flatnonzero(d2 <= self.active_radius**2)

    def sweep(self, rng: np.random.Generator, robot_positions: np.ndarray) -> int:
        """One control step's trial moves; returns how many were accepted."""
        sc = self.scene
        if sc.n_rbc == 0:
            return 0
        robots = np.asarray(robot_positions, float).reshape(-1, 3)
        eligible = self._eligible(robots)
        if len(eligible) == 0:
            return 0
        n_moves = self.moves_per_step if self.move_rate is None else int(rng.poisson(self.move_rate * len(eligible)))
        if n_moves == 0:
            return 0
        first_pose: dict[int, tuple] = {}  # where each moved RBC was before the sweep
        accepted = 0
        occ = self.grid.occ.reshape(-1)  # a view
        for j in eligible[rng.integers(0, len(eligible), n_moves)]:
            c0, a0, s = sc.centres[j].copy(), sc.axes[j].copy(), sc.scales[j]
            c1 = c0 + rng.normal(0.0, self.step, 3)
            a1 = a0 + rng.normal(0.0, self.tilt, 3)
            a1 /= np.linalg.norm(a1)
            old = self._voxels.get(int(j))
            if old is None:
                old, _ = self._raster(c0, a0, s)
            new, inside = self._raster(c1, a1, s)
            occ[old] = 0
            if inside and not occ[new].any() and not rbcs_contain(c1, a1, s, robots).any():
                occ[new] = 1
                self._voxels[int(j)] = new
                sc.centres[j], sc.axes[j] = c1, a1
                first_pose.setdefault(int(j), (c0, a0))
                accepted += 1
            else:
                occ[old] = 1
                self._voxels[int(j)] = old
        if first_pose:
            moved = np.array(sorted(first_pose))
            old = [first_pose[j] for j in moved]
            self._update_grids(moved, np.array([c for c, _ in old]), np.array([a for _, a in old]))
        return accepted

    def _update_grids(self, moved: np.ndarray, old_centres: np.ndarray, old_axes: np.ndarray) -> None:
        sc = self.scene
        sa = sc.arrays
        h = sc.grid_fine
        s = sc.scales[moved][:, None]
        boxes = []
        for c, a in ((old_centres, old_axes), (sc.centres[moved], sc.axes[moved])):
            # the padded RBC's extent per axis (its bounding box), as the coarse grid's test
            reach = padded_extent(s, ROBOT_RADIUS, a)
            lo = np.floor((c - reach - sa.origin) / h).astype(np.int64) - 1
            hi = np.ceil((c + reach - sa.origin) / h).astype(np.int64) + 2
            boxes.append((lo, hi))
        if sc.vessel.kind == FREE and any(np.any(lo < 0) or np.any(hi > sa.fine_dims) for lo, hi in boxes):
            # An RBC reaches beyond the grids, where points are only tested against the wall.
            # In a vessel they are outside the lumen (the grids hold its box), so blocked
            # anyway; in free space the grids must grow around the RBC.
            sc.refresh()
            self._relist()
            return
        state = sa.fine_state.reshape(tuple(sa.fine_dims))  # a view: marks the scene's grid
        for lo_all, hi_all in boxes:
            for lo, hi in zip(np.maximum(lo_all, 0), np.minimum(hi_all, sa.fine_dims), strict=True):
                state[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]] = CELL_MIXED
        drift = np.linalg.norm(sc.centres[moved] - self._listed_at[moved], axis=1)
        if np.any(drift > LIST_SKIN):
            self._relist()
        else:
            sa.rbcs[moved] = pack_rbcs(sc.centres[moved], sc.axes[moved], sc.scales[moved])


#: How the RBCs move when ``world.rbc_motion.enabled``.
RBC_MOTION_MODES = ("brownian", "flow")


@dataclass(frozen=True)
class RBCMotionParams:
    """``world.rbc_motion``: whether the RBCs move, and their Brownian motion (module doc).

    :param enabled: move the RBCs (False: still, as in the paper's main results)
    :param mode: ``brownian`` (Monte Carlo diffusion) or ``flow`` (RBCs carried by the blood flow,
        :class:`~microbot_rl.world.rbc_flow.RBCFlowMotion`, which needs ``world.flow.kind =
        poiseuille``; the diffusion keys are then unused)
    :param diffusion: translational diffusion coefficient of an RBC (a^2/tau)
    :param rotational_diffusion: rotational diffusion coefficient of its axis (1/tau)
    :param step: standard deviation of a trial displacement per axis (a)
    :param active_radius: RBCs farther than this from every robot stay put (a)
    """

    enabled: bool = False
    diffusion: float = 0.26
    rotational_diffusion: float = 0.0074
    step: float = 0.5
    active_radius: float = 20.0
    mode: str = "brownian"

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool):
            raise ConfigError("world.rbc_motion.enabled", self.enabled, "true or false")
        if self.mode not in RBC_MOTION_MODES:
            raise ConfigError("world.rbc_motion.mode", self.mode, f"one of {list(RBC_MOTION_MODES)}")
        check_range("world.rbc_motion.diffusion", self.diffusion, 0.0)
        check_range("world.rbc_motion.rotational_diffusion", self.rotational_diffusion, 0.0)
        check_range("world.rbc_motion.step", self.step, 0.0, 5.0, low_inclusive=False)
        check_range("world.rbc_motion.active_radius", self.active_radius, 0.0)

    def move_rate(self, t_c: float) -> float:
        """Trial moves per RBC per control step of ``t_c`` (tau) that give the diffusion."""
        return 2.0 * self.diffusion * t_c / self.step**2

    def check_flow(self, flow: FlowParams) -> None:
        """Refuse a flow motion without a Poiseuille flow (``world.flow.kind``), before any work."""
        if self.enabled and self.mode == "flow" and flow.kind != "poiseuille":
            raise ConfigError(
                "world.flow.kind", flow.kind, "poiseuille with world.rbc_motion.mode = flow (RBCs follow the vessel's flow)"
            )

    def start(
        self, scene: Scene, t_c: float, flow: VelocityField | None = None
    ) -> tuple[Scene, RBCMotion | RBCFlowMotion | None]:
        """The scene an episode or rollout runs in, and the motion that moves it: the placed
        ``scene`` itself and None while the RBCs are still, else a fresh copy of it (so
        nothing leaks into the next episode or rollout) with its motion. ``flow`` is the flow
        that ``mode: flow`` carries the RBCs with (None: still fluid, the RBCs stay put)."""
        if not self.enabled or scene.n_rbc == 0:
            return scene, None
        voxel = scene.spec.placement_voxel if scene.spec is not None else 0.4
        if self.mode == "flow":
            flow_segments(scene.vessel, flow)  # a ConfigError before the copy
            run = fresh_copy(scene)
            return run, RBCFlowMotion(run, flow, t_c, voxel=voxel)
        rate = self.move_rate(t_c)
        if rate > 1.0:
            raise ConfigError(
                "world.rbc_motion.step",
                self.step,
                f"at least sqrt(2 diffusion t_c) = "
                f"{math.sqrt(2 * self.diffusion * t_c):.3g} a (one move per RBC "
                "and control step at most)",
            )
        run = fresh_copy(scene)
        tilt = self.step * math.sqrt(self.rotational_diffusion / self.diffusion) if rate else 0.0
        motion = RBCMotion(run, self.step, tilt, voxel=voxel, move_rate=rate, active_radius=self.active_radius)
        return run, motion


#: The paper's setting: RBCs still.
STILL = RBCMotionParams()
