"""Frames of the navigation world as RGB arrays: robots, targets, RBCs, the vessel wall and the
sensor cube, drawn with matplotlib's Agg canvas into ``(H, W, 3)`` ``uint8`` arrays.

One implementation serves :meth:`MicrobotNavEnv.render <microbot_rl.nav.env.MicrobotNavEnv.render>`
(one robot, its target, the RBCs near it and its sensor cube) and the movies of
:mod:`microbot_rl.experiments.movies` (saved trajectories replayed among the RBCs of their map).
Matplotlib's 3D axes (``mplot3d``) rather than an OpenGL renderer: it is already a dependency,
needs no display and draws a few hundred translucent polygons a frame in tens of milliseconds.

What is drawn: each RBC as its rim, the circle of radius ``4 s`` about its centre in the plane
normal to its axis (the disc seen face on; the biconcave thickness is left out), the vessel
wall as a translucent surface, robots as dots with a short orientation tick, and the sensor
cube as the wireframe of the voxels the policy reads (edges along ``p, q1, q2``) with its
blocked voxels as points. mplot3d sorts polygons in painter's order only within one
collection, so robots, trails and targets are drawn after the RBCs and the wall with
``computed_zorder`` off: a robot is never hidden behind an RBC.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

from microbot_rl.world.rbc import RIM_RADIUS
from microbot_rl.world.robot import frames
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import CurvedVessel, StraightVessel, Vessel
from microbot_rl.world.voxel_sensor import VoxelSensor

RBC_FACE = (0.80, 0.15, 0.15, 0.45)
RBC_EDGE = (0.55, 0.05, 0.05, 0.8)
WALL_COLOUR = (0.55, 0.60, 0.75)
SENSOR_COLOUR = "tab:blue"
TARGET_COLOUR = "gold"
#: Vertices of an RBC's rim polygon.
RIM_VERTICES = 18


def rbc_rims(centres: np.ndarray, axes: np.ndarray, scales: np.ndarray, n: int = RIM_VERTICES) -> np.ndarray:
    """Rim polygons ``(M, n, 3)``: circles of radius ``4 s`` about the centres, normal to the
    axes (the outline of each RBC's disc)."""
    centres = np.asarray(centres, float).reshape(-1, 3)
    axes = np.asarray(axes, float).reshape(-1, 3)
    helper = np.where(np.abs(axes[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    u = np.cross(axes, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(axes, u)
    phi = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    radius = RIM_RADIUS * np.asarray(scales, float).reshape(-1, 1, 1)
    ring = np.cos(phi)[None, :, None] * u[:, None] + np.sin(phi)[None, :, None] * v[:, None]
    return centres[:, None, :] + radius * ring


def wall_surface(
    vessel: Vessel, z_low: float, z_high: float, n_theta: int = 40, n_z: int = 60
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Grid ``X, Y, Z`` of the lumen's wall between ``z_low`` and ``z_high`` (clipped to the
    vessel); ``None`` in free space."""
    if not isinstance(vessel, StraightVessel | CurvedVessel):
        return None
    z = np.linspace(max(z_low, 0.0), min(z_high, vessel.length), n_z)
    theta = np.linspace(0.0, 2 * np.pi, n_theta)
    if isinstance(vessel, StraightVessel):
        radius, y_axis = np.full_like(z, vessel.radius), np.zeros_like(z)
    else:
        radius, y_axis = vessel.radius_at(z), vessel.centreline(z)[:, 1]
    x = radius[:, None] * np.cos(theta)[None]
    y = y_axis[:, None] + radius[:, None] * np.sin(theta)[None]
    return x, y, np.repeat(z[:, None], n_theta, axis=1)


def piece_surfaces(vessel: Vessel, n_theta: int = 24, n_along: int = 2) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Grids ``X, Y, Z`` of a vessel network's lumen, one truncated cone a straight piece (its
    round-cone wall between the two end circles; the junctions' spherical blends are left out);
    empty for a vessel without pieces."""
    pieces = getattr(vessel, "pieces", None)
    if pieces is None:
        return []
    theta = np.linspace(0.0, 2 * np.pi, n_theta)
    t = np.linspace(0.0, 1.0, n_along)
    grids = []
    for (a, b), (r_a, r_b) in zip(np.asarray(pieces, float), np.asarray(vessel.piece_radius, float), strict=True):
        axis = (b - a) / np.linalg.norm(b - a)
        helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = np.cross(axis, helper)
        u /= np.linalg.norm(u)
        v = np.cross(axis, u)
        radius = (r_a + t * (r_b - r_a))[:, None, None]
        ring = np.cos(theta)[None, :, None] * u + np.sin(theta)[None, :, None] * v
        pts = (a + t[:, None] * (b - a))[:, None, :] + radius * ring
        grids.append((pts[..., 0], pts[..., 1], pts[..., 2]))
    return grids


def cube_edges(centre: np.ndarray, ori: np.ndarray, edge: float) -> np.ndarray:
    """The 12 edges ``(12, 2, 3)`` of a cube of side ``edge`` about ``centre``, aligned with the
    robot's frame ``(p, q1, q2)`` (:func:`microbot_rl.world.robot.frames`)."""
    p = np.asarray(ori, float).reshape(1, 3)
    p = p / np.linalg.norm(p)
    q1, q2 = frames(np.ascontiguousarray(p))
    basis = np.concatenate([p, q1, q2]) * (edge / 2)
    corners = {s: np.asarray(centre, float) + np.asarray(s) @ basis for s in itertools.product((-1, 1), repeat=3)}
    pairs = [(a, b) for a, b in itertools.combinations(corners, 2) if sum(x != y for x, y in zip(a, b, strict=True)) == 1]
    return np.array([[corners[a], corners[b]] for a, b in pairs])


def rbcs_in_box(scene: Scene, low: np.ndarray, high: np.ndarray, margin: float = 8.0) -> np.ndarray:
    """Indices of the scene's RBCs whose centres lie in the box grown by ``margin``."""
    c = scene.centres
    inside = np.all((c >= np.asarray(low) - margin) & (c <= np.asarray(high) + margin), axis=1)
    return np.flatnonzero(inside)


class FrameCanvas:
    """A figure of exactly ``width`` x ``height`` pixels with ``n_panels`` 3D panels side by
    side, drawn off screen (its own Agg canvas: no pyplot, no global figure to close).

    :param width: frame width in pixels (a multiple of 16 suits video encoders)
    :param height: frame height in pixels
    :param n_panels: 3D axes, left to right
    :param title: room above the panels for a title, as a fraction of the height
    """

    DPI = 100

    def __init__(self, width: int = 480, height: int = 480, n_panels: int = 1, title: float = 0.08) -> None:
        self.fig = Figure(figsize=(width / self.DPI, height / self.DPI), dpi=self.DPI)
        FigureCanvasAgg(self.fig)
        self.fig.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=1.0 - title, wspace=0.0)
        self.panels = [self.fig.add_subplot(1, n_panels, i + 1, projection="3d") for i in range(n_panels)]
        self.size = (height, width)

    def array(self) -> np.ndarray:
        """The frame as it is now, ``(height, width, 3)`` ``uint8``."""
        self.fig.canvas.draw()
        rgb = np.asarray(self.fig.canvas.buffer_rgba())[..., :3]
        assert rgb.shape[:2] == self.size, (rgb.shape, self.size)
        return rgb.copy()


def style_panel(
    ax,
    low: Sequence[float],
    high: Sequence[float],
    title: str = "",
    elev: float = 18.0,
    azim: float = -60.0,
    fontsize: float = 7.0,
) -> None:
    """Limits, equal scale on the three axes, the view, small ticks and labelled axes (a)."""
    low, high = np.asarray(low, float), np.asarray(high, float)
    ax.computed_zorder = False
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_zlim(low[2], high[2])
    ax.set_box_aspect(np.maximum(high - low, 1e-6), zoom=0.85)
    ax.view_init(elev=elev, azim=azim)
    ax.locator_params(nbins=4)  # few ticks: their labels are much of a frame's drawing time
    ax.tick_params(labelsize=fontsize - 1.5, pad=0)
    for name in ("x", "y", "z"):
        getattr(ax, f"set_{name}label")(f"{name} (a)", fontsize=fontsize - 1, labelpad=-6)
    for pane in (ax.xaxis, ax.yaxis, ax.zaxis):
        pane.set_pane_color((0.97, 0.97, 0.97, 1.0))
    if title:
        ax.set_title(title, fontsize=fontsize, pad=0)


def draw_wall(ax, vessel: Vessel, z_low: float, z_high: float, clip: bool = False) -> list:
    """The vessel wall between ``z_low`` and ``z_high`` as a translucent surface (nothing in
    free space; a network's whole lumen, :func:`piece_surfaces`); ``clip`` hides what lies
    outside the panel's limits."""
    grid = wall_surface(vessel, z_low, z_high)
    if grid is None:
        return [
            ax.plot_surface(*g, color=WALL_COLOUR, alpha=0.10, linewidth=0, shade=False, axlim_clip=clip, zorder=1)
            for g in piece_surfaces(vessel)
        ]
    surface = ax.plot_surface(
        *grid, color=WALL_COLOUR, alpha=0.12, linewidth=0, shade=False, rstride=1, cstride=1, axlim_clip=clip, zorder=1
    )
    rings = [
        ax.plot(grid[0][i], grid[1][i], grid[2][i], color=WALL_COLOUR, lw=0.5, alpha=0.6, axlim_clip=clip, zorder=1)[0]
        for i in (0, -1)
    ]
    return [surface, *rings]


def draw_rbcs(ax, scene: Scene, index: np.ndarray | None = None, clip: bool = False) -> Poly3DCollection:
    """The scene's RBCs (those of ``index``; all if None) as translucent rim discs."""
    idx = np.arange(scene.n_rbc) if index is None else np.asarray(index, int)
    rims = rbc_rims(scene.centres[idx], scene.axes[idx], scene.scales[idx])
    discs = Poly3DCollection(list(rims), facecolor=RBC_FACE, edgecolor=RBC_EDGE, linewidth=0.3, axlim_clip=clip, zorder=2)
    ax.add_collection3d(discs)
    return discs


def draw_sensor(ax, pos: np.ndarray, ori: np.ndarray, sensor: VoxelSensor, voxels: np.ndarray | None = None) -> list:
    """The sensor cube about ``pos`` (aligned with the robot's frame) and, given ``voxels``
    (the ``(n, n, n)`` reading), the centres of its blocked voxels as points."""
    edges = Line3DCollection(cube_edges(pos, ori, sensor.range), colors=SENSOR_COLOUR, linewidths=0.7, alpha=0.8, zorder=3)
    ax.add_collection3d(edges)
    out = [edges]
    if voxels is not None:
        centres = sensor.voxel_centres(pos, ori)[0][np.asarray(voxels, bool)]
        if len(centres):
            out.append(ax.scatter(*centres.T, s=1.0, color=SENSOR_COLOUR, alpha=0.35, depthshade=False, zorder=3))
    return out


def draw_robots(
    ax, pos: np.ndarray, ori: np.ndarray | None = None, colours="k", tick: float = 4.0, size: float = 12.0, clip: bool = False
) -> list:
    """Robots as dots at ``pos`` ``(N, 3)`` (one colour, or one per robot) with, given ``ori``,
    a tick ``tick`` a long along their orientation. The dots are the first artist returned;
    :func:`move_points` moves them."""
    pos = np.asarray(pos, float).reshape(-1, 3)
    dots = ax.scatter(*pos.T, s=size, c=colours, edgecolors="k", linewidths=0.5, depthshade=False, zorder=5, axlim_clip=clip)
    out = [dots]
    if ori is not None:
        ori = np.asarray(ori, float).reshape(-1, 3)
        ticks = np.stack([pos, pos + tick * ori / np.linalg.norm(ori, axis=1, keepdims=True)], 1)
        out.append(ax.add_collection3d(Line3DCollection(ticks, colors=colours, linewidths=1.2, zorder=5)))
    return out


def move_points(dots, pos: np.ndarray, clip: bool = False) -> None:
    """Move the points of a 3D scatter (``draw_robots``' dots) to ``pos`` ``(N, 3)``."""
    pos = np.asarray(pos, float).reshape(-1, 3)
    dots.set_offsets(pos[:, :2])
    dots.set_3d_properties(pos[:, 2], "z", axlim_clip=clip)


def draw_targets(ax, targets: np.ndarray, marker: str = "*", size: float = 9.0) -> list:
    """Targets ``(N, 3)`` as markers."""
    t = np.asarray(targets, float).reshape(-1, 3)
    return [ax.plot(*t.T, marker, color=TARGET_COLOUR, mec="k", mew=0.4, ms=size, ls="none", zorder=4)[0]]


def render_state(
    canvas: FrameCanvas,
    scene: Scene,
    pos: np.ndarray,
    ori: np.ndarray,
    target: np.ndarray,
    sensor: VoxelSensor,
    title: str = "",
) -> np.ndarray:
    """One frame of a robot: the box about it and its target, the wall and the RBCs in it, the
    sensor cube with its blocked voxels, the robot, its orientation and the target."""
    pos, target = np.asarray(pos, float), np.asarray(target, float)
    centre = 0.5 * (pos + target)
    # the box holds the target and the whole cube, however it is turned
    half = max(0.5 * float(np.max(np.abs(target - pos))) + 6.0, 0.5 * np.sqrt(3) * sensor.range)
    low, high = centre - half, centre + half
    ax = canvas.panels[0]
    ax.cla()
    style_panel(ax, low, high, title=title)
    draw_wall(ax, scene.vessel, low[2], high[2], clip=True)
    draw_rbcs(ax, scene, rbcs_in_box(scene, low, high), clip=True)
    voxels = sensor.sense(scene.arrays, pos[None], ori[None])[0]
    draw_sensor(ax, pos, ori, sensor, voxels)
    ax.plot(*np.stack([pos, target]).T, color=TARGET_COLOUR, lw=0.8, ls="--", zorder=4)
    draw_targets(ax, target[None])
    draw_robots(ax, pos[None], ori[None])
    return canvas.array()
