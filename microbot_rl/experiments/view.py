"""An interactive 3-D view of one figure case (``python -m microbot_rl.view figure=fig3
case=R50_f10``): the vessel wall, the RBCs of the case's first map, the robots' trajectories
and their targets, as one self-contained HTML file (plotly, with plotly.js inlined).

Everything comes from what the figure saved: the trajectories from
``results/<fig>/plot_data/trajectories.csv`` (the first map's robots, as the figure draws them)
and the map from the case's recorded world spec (``cases/<case>.json``, written by the compute
stage), rebuilt with :func:`~microbot_rl.world.maps.make_scene` (the map cache makes that
instant once placed). On a fresh clone, where the case records are not committed, the world
spec is derived from the figure config exactly as the compute stage derives it.

Plotly rather than matplotlib: a WebGL scene a reader can rotate and zoom, in a file that opens
in any browser without a server.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import plotly.graph_objects as go
from omegaconf import DictConfig

from microbot_rl.errors import ConfigError
from microbot_rl.experiments import fig2, fig3, fig4, fig_network
from microbot_rl.experiments.cases import LATTICE, parse_case, read_plot_data
from microbot_rl.experiments.path_cases import AxisPathCase, PathCase, case_map_seeds
from microbot_rl.io import atomic_write
from microbot_rl.nav.render import piece_surfaces, wall_surface
from microbot_rl.world.maps import make_scene
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import StraightVessel, Vessel

#: Figures with a view: those that save 3-D trajectories.
FIGURES = ("fig2", "fig3", "fig4", "fig_network")
#: Angles and profile points of an RBC's surface mesh (a few hundred triangles a cell).
RBC_ANGLES = 16
RBC_PROFILE = 4


@dataclass(frozen=True)
class CaseView:
    """What the view of a case shows.

    :param title: the figure, case and map
    :param trajectories: one robot a group (``robot``, ``x``, ``y``, ``z``; a)
    :param world: the map's world spec; None in free space without a map (Fig. 2)
    :param targets: ``(K, 3)`` target points (a)
    :param path: ``(P, 3)`` the path the robots follow (a); None for target cases
    :param source: where the world spec came from (``case record`` or ``figure config``)
    """

    title: str
    trajectories: pd.DataFrame
    world: WorldSpec | None
    targets: np.ndarray
    path: np.ndarray | None
    source: str


def rbc_surface(
    centres: np.ndarray,
    axes: np.ndarray,
    scales: np.ndarray,
    n_angles: int = RBC_ANGLES,
    n_profile: int = RBC_PROFILE,
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(V, 3)`` and triangles ``(T, 3)`` of the cells' closed surfaces.

    Each cell is its shape's surface of revolution (:mod:`microbot_rl.world.rbc`): the faces
    ``h = +-(0.5 s + 0.2 rho)`` for ``rho`` in ``[0, 4 s]``, closed by the rim ``rho = 4 s``,
    turned about the cell's axis.
    """
    centres = np.asarray(centres, float).reshape(-1, 3)
    axes = np.asarray(axes, float).reshape(-1, 3)
    scales = np.asarray(scales, float).reshape(-1)
    m = len(scales)
    # Profile (rho, h) in units of s: over the top face to the rim and back under the bottom.
    rho = np.linspace(0.0, 4.0, n_profile + 1)
    top = np.stack([rho, 0.5 + 0.2 * rho], axis=1)
    profile = np.concatenate([top, top[::-1] * [1.0, -1.0]])  # (P, 2)
    helper = np.where(np.abs(axes[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    u = np.cross(axes, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(axes, u)
    phi = np.linspace(0.0, 2 * np.pi, n_angles, endpoint=False)
    ring = np.cos(phi)[:, None, None] * u[None] + np.sin(phi)[:, None, None] * v[None]  # (A,M,3)
    s = scales[None, None, :, None]
    verts = (
        centres[None, None]
        + s * profile[:, 0, None, None, None] * ring[None]
        + s * profile[:, 1, None, None, None] * axes[None, None]
    )  # (P, A, M, 3)
    n_p = len(profile)
    verts = verts.transpose(2, 0, 1, 3).reshape(-1, 3)  # cell-major: index (c, p, a)
    p, a = np.meshgrid(np.arange(n_p - 1), np.arange(n_angles), indexing="ij")
    p, a = p.ravel(), a.ravel()
    a1 = (a + 1) % n_angles
    quad = np.stack([p * n_angles + a, p * n_angles + a1, (p + 1) * n_angles + a1, (p + 1) * n_angles + a], axis=1)
    tri = np.concatenate([quad[:, [0, 1, 2]], quad[:, [0, 2, 3]]])
    offsets = (np.arange(m) * n_p * n_angles)[:, None, None]
    return verts, (tri[None] + offsets).reshape(-1, 3)


def _recorded_world(out_dir: Path, case: str) -> WorldSpec | None:
    """The first map of the case's record (``cases/<case>.json``), if the record exists."""
    record = Path(out_dir) / "cases" / f"{case}.json"
    if not record.is_file():
        return None
    worlds = json.loads(record.read_text()).get("worlds") or []
    if not worlds:
        return None
    return WorldSpec.from_dict(min(worlds, key=lambda w: w["seed"]))


def _first_world(spec: PathCase, cfg: DictConfig, vessel: Vessel) -> WorldSpec:
    """The map whose robots the plot data keeps: the case's lowest map seed."""
    return WorldSpec(vessel, spec.rbc_fraction, min(case_map_seeds(spec, cfg.params)))


def _fig3(case: str, spec: AxisPathCase, cfg: DictConfig):
    p = cfg.params
    spec = dataclasses.replace(spec, length=float(spec.length or p.length))
    vessel = spec.vessel()
    world = _first_world(spec, cfg, vessel)
    if spec.kind == "lattice":
        return world, None, lambda scene, start: _lattice_targets(scene, start)
    path = spec.waypoints(vessel)
    return world, path, None


def _lattice_targets(scene: Scene, start: np.ndarray) -> np.ndarray:
    """Fig. 3A, B's targets: the lattice about the start that lies free inside the lumen."""
    targets = start + LATTICE
    return targets[~scene.blocked(targets) & ~scene.vessel.outside(targets, 2.0, 2.0)]


def _fig4(case: str, spec: PathCase, cfg: DictConfig):
    p = cfg.params
    world = _first_world(spec, cfg, StraightVessel(p.radius, p.length))
    return world, fig4.patrol_path(p).sample(1.0), None


def _fig2(case: str, spec: fig2.Fig2Case, cfg: DictConfig):
    if spec.kind == "maps":
        raise ConfigError("case", case, "a case with trajectories (maps has none)")
    targets = LATTICE if spec.kind == "lattice" else fig2.LOCALISATION_TARGET[None]
    return None, None, lambda scene, start: targets


def _fig_network(case: str, spec: fig_network.NetworkCase, cfg: DictConfig):
    """The case's first network; its example delivery's route (``params.example``), which needs
    the placed map (start and goal moved off any RBC), so it comes as a function of the scene."""
    p = cfg.params
    world = fig_network.world_of(p, spec, min(int(s) for s in spec.map_seeds or p.map_seeds))

    def route(scene: Scene) -> np.ndarray:
        example = [d for d in fig_network.deliveries(scene, p, world.seed) if d.direction == str(p.example.direction)]
        return example[0].waypoints

    return world, route, None


_CASE_WORLD = {"fig2": _fig2, "fig3": _fig3, "fig4": _fig4, "fig_network": _fig_network}
_MODULES = {"fig2": fig2, "fig3": fig3, "fig4": fig4, "fig_network": fig_network}


def case_view(cfg: DictConfig) -> tuple[CaseView, Scene | None]:
    """The view of ``cfg.case`` of ``cfg.figure_name`` (a composed ``conf/view.yaml``) and its
    map (placed, or read from ``paths.scene_dir``).

    :raises ConfigError: for a figure without a view, an unknown case, or a case whose
        trajectories the plot data does not hold
    """
    figure, case = str(cfg.figure_name), cfg.case
    if figure not in FIGURES:
        raise ConfigError("figure", figure, f"one of {list(FIGURES)}")
    if case is None or case not in cfg.cases:
        raise ConfigError("case", case, f"a case of {figure}: {sorted(cfg.cases)}")
    spec = parse_case(case, cfg.cases[case], _MODULES[figure].CASE)
    world, path, targets_of = _CASE_WORLD[figure](case, spec, cfg)
    saved = read_plot_data(Path(cfg.out_dir), "trajectories")
    traj = saved[saved.case == case] if len(saved) else saved
    if traj.empty:
        held = sorted(set(saved.case)) if len(saved) else []
        raise ConfigError("case", case, f"a case whose trajectories {figure}'s plot data holds: {held}")
    if "robot" not in traj:
        traj = traj.assign(robot=0)
    recorded = _recorded_world(Path(cfg.out_dir), case) if world is not None else None
    source = "case record" if recorded is not None else "figure config"
    world = recorded or world
    scene = make_scene(world, cfg.paths.scene_dir) if world is not None else None
    start = traj[traj.robot == traj.robot.min()][["x", "y", "z"]].to_numpy()[0]
    if callable(path):
        path = path(scene)
    if targets_of is not None:
        targets = targets_of(scene, start)
    else:
        targets = path[-1:]
    where = f"map seed {world.seed}" if world is not None and world.rbc_fraction > 0 else ""
    title = f"{figure} {case}" + (f" ({world.vessel.label()}, {where})" if where else "")
    return CaseView(title, traj, world, np.asarray(targets, float), path, source), scene


def case_figure(view: CaseView, scene: Scene | None) -> go.Figure:
    """The plotly figure of a case: wall, RBCs, trajectories (one colour a robot), targets."""
    fig = go.Figure()
    if scene is not None:
        z_low, z_high = scene.vessel.bounds()[0][2], scene.vessel.bounds()[1][2]
        wall = wall_surface(scene.vessel, z_low, z_high, n_theta=48, n_z=80)
        for k, piece in enumerate(piece_surfaces(scene.vessel, n_theta=32)):
            fig.add_trace(
                go.Surface(
                    x=piece[0],
                    y=piece[1],
                    z=piece[2],
                    opacity=0.15,
                    colorscale=[[0, "#8c99bf"], [1, "#8c99bf"]],
                    showscale=False,
                    name="vessel lumen",
                    legendgroup="lumen",
                    showlegend=k == 0,
                    hoverinfo="skip",
                )
            )
        if wall is not None:
            fig.add_trace(
                go.Surface(
                    x=wall[0],
                    y=wall[1],
                    z=wall[2],
                    opacity=0.15,
                    colorscale=[[0, "#8c99bf"], [1, "#8c99bf"]],
                    showscale=False,
                    name="vessel wall",
                    showlegend=True,
                    hoverinfo="skip",
                )
            )
        if scene.n_rbc:
            verts, tri = rbc_surface(scene.centres, scene.axes, scene.scales)
            fig.add_trace(
                go.Mesh3d(
                    x=verts[:, 0],
                    y=verts[:, 1],
                    z=verts[:, 2],
                    i=tri[:, 0],
                    j=tri[:, 1],
                    k=tri[:, 2],
                    color="#c62828",
                    opacity=0.3,
                    flatshading=True,
                    name=f"RBCs ({scene.n_rbc})",
                    showlegend=True,
                    hoverinfo="skip",
                )
            )
    if view.path is not None:
        fig.add_trace(
            go.Scatter3d(
                x=view.path[:, 0],
                y=view.path[:, 1],
                z=view.path[:, 2],
                mode="lines",
                line={"color": "black", "width": 3, "dash": "dash"},
                name="path",
            )
        )
    for i, (robot, r) in enumerate(view.trajectories.groupby("robot")):
        fig.add_trace(
            go.Scatter3d(
                x=r.x,
                y=r.y,
                z=r.z,
                mode="lines",
                line={"width": 3},
                name=f"robot {robot}",
                legendgroup="robots",
                showlegend=i < 8,
            )
        )
    t = view.targets
    fig.add_trace(
        go.Scatter3d(
            x=t[:, 0],
            y=t[:, 1],
            z=t[:, 2],
            mode="markers",
            marker={"symbol": "diamond", "size": 5, "color": "gold", "line": {"color": "black", "width": 1}},
            name="targets" if len(t) > 1 else "target",
        )
    )
    axis, n = {"showbackground": False}, view.trajectories.robot.nunique()
    where = "free space, no map" if view.world is None else f"map from the {view.source}"
    fig.add_annotation(text=where, xref="paper", yref="paper", x=0, y=0, showarrow=False, font={"size": 11, "color": "#555"})
    fig.update_layout(
        title={"text": f"{view.title}: {n} robot{'s' * (n != 1)}", "font": {"size": 15}},
        scene={
            "xaxis": {**axis, "title": {"text": "x (a)"}},
            "yaxis": {**axis, "title": {"text": "y (a)"}},
            "zaxis": {**axis, "title": {"text": "z (a)"}},
            "aspectmode": "data",
        },
        legend={"itemsizing": "constant"},
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
    )
    return fig


def write_case_html(cfg: DictConfig) -> Path:
    """Write the view of ``cfg.case`` to ``cfg.out`` (default
    ``<paths.output_dir>/<figure>_<case>.html``): one HTML file with plotly.js inlined."""
    view, scene = case_view(cfg)
    fig = case_figure(view, scene)
    out = Path(cfg.out or Path(cfg.paths.output_dir) / f"{cfg.figure_name}_{cfg.case}.html")
    atomic_write(out, lambda tmp: fig.write_html(tmp, include_plotlyjs=True, full_html=True))
    return out


__all__ = ["FIGURES", "CaseView", "case_figure", "case_view", "rbc_surface", "write_case_html"]
