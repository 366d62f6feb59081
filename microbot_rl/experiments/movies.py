"""Movies S1-S4: the saved trajectories of Figs. 2-4 replayed among the cells of their maps.

Nothing is simulated. Each movie (a case of ``conf/figure/movies.yaml``, :class:`MovieCase`)
reads the trajectories a figure's aggregate stage committed under
``results/<fig>/plot_data/trajectories.csv`` and draws one 3D panel per figure case with the
frame code of :mod:`microbot_rl.nav.render` (the same drawing as the env's ``render()``):

- S1 (Fig. 2): the 26 lattice targets in free space, still fluid and a uniform flow along x;
- S2 (Fig. 3C-I): R12 10 %, R25 10 %, R50 5 %, R50 10 % side by side, the paper's order;
- S3 (Fig. 3J-L): the curved vessels;
- S4 (Fig. 4): the patrol at 0, 5 and 10 % RBCs;
- S5 (the network figure, ``conf/figure/movie_network.yaml``, made by ``make fig-network``):
  deliveries to a leaf site of a vessel network in its Hagen-Poiseuille flow, the whole lumen
  drawn (:func:`~microbot_rl.nav.render.piece_surfaces`).

The RBCs are not stored with the trajectories: each panel's map is rebuilt from its world spec
(:func:`~microbot_rl.world.maps.make_scene`, cached under ``paths.scene_dir``), taken from the
figure's own config (``conf/figure/<fig>.yaml``): the vessel of the case and the lowest of its
map seeds, the map the figures' plot data keep. Since a robot centre never enters a padded
cell, the rebuilt map is checked against the trajectories (:func:`inside_obstacles`): if more
than ``params.max_blocked`` of their points lie deeper than ``params.position_tolerance``
inside an obstacle (none do on their own map; 9-58 % did on other maps of the same kind), the
trajectories were made on another map and the movie refuses to draw them. Long vessels are
shown through a window of ``window`` a that follows the robots up the vessel; only the cells
within ``rbc_near`` a of a panel's trajectories are drawn, so the robots stay in sight.

Frames are matplotlib (Agg) images; the MP4 (H.264) is written by imageio-ffmpeg's
``write_frames``, which streams frames to the ffmpeg binary it ships. ``aggregate`` reads every
movie back and writes ``metrics.csv`` (frames, size, duration, the maps drawn); ``plot`` draws
``movies.png``, frames from each movie, read back from the MP4s.
"""

from __future__ import annotations

import dataclasses
import os
import time
from dataclasses import dataclass
from pathlib import Path

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pandas as pd
from matplotlib import colormaps
from mpl_toolkits.mplot3d.art3d import Line3DCollection
from omegaconf import DictConfig, OmegaConf
from scipy.spatial import cKDTree

from microbot_rl.errors import ConfigError, check_int, check_range
from microbot_rl.experiments.cases import (
    LATTICE,
    finished_cases,
    parse_case,
    read_plot_data,
    run_case,
    write_metrics,
)
from microbot_rl.experiments.fig2 import Fig2Case
from microbot_rl.experiments.fig4 import Fig4Case, patrol_path
from microbot_rl.experiments.fig_network import NetworkCase, deliveries, world_of
from microbot_rl.experiments.path_cases import AxisPathCase, case_map_seeds
from microbot_rl.experiments.plot_style import plt, save_figure
from microbot_rl.io import atomic_write
from microbot_rl.nav.render import (
    FrameCanvas,
    draw_rbcs,
    draw_robots,
    draw_targets,
    draw_wall,
    move_points,
    style_panel,
)
from microbot_rl.provenance import file_hash, provenance
from microbot_rl.world.maps import make_scene
from microbot_rl.world.rbc import rbcs_contain
from microbot_rl.world.scene import ROBOT_RADIUS, Scene
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import FreeSpace, StraightVessel

SOURCES = ("fig2", "fig3", "fig4", "fig_network")


@dataclass
class MovieCase:
    """One movie (keys of ``cases.<name>`` in ``conf/figure/movies.yaml``)."""

    source: str  # fig2 | fig3 | fig4 | fig_network: the figure whose plot data are replayed
    panels: list[str]  # cases of that figure, one panel each, left to right
    titles: list[str]  # a title per panel
    title: str = ""  # the movie's title, before the clock
    window: float | None = None  # a: a z window this high follows the robots; None: whole box
    rbc_near: float = 15.0  # a: cells within this distance of a panel's trajectories are drawn
    robots: int | None = None  # robots a panel (the first saved); None: all saved
    step_stride: int | None = None  # control steps between saved rows, for data without ``t``
    trail: float | None = None  # tau: the trail shows this much of the past; None: all of it
    size: list[int] | None = None  # [width, height] in pixels; None: params.width, height
    elev: float = 18.0  # camera elevation (degrees)
    azim: float = -60.0  # camera azimuth (degrees)


CASE = MovieCase


@dataclass
class Panel:
    """What one panel replays: robot tracks on a map, with what the figure shows beside them."""

    title: str
    scene: Scene
    world: WorldSpec | None  # None: free space (no map)
    times: list[np.ndarray]  # per robot, (T_i,) in tau
    tracks: list[np.ndarray]  # per robot, (T_i, 3) in a
    cells: np.ndarray  # indices of the RBCs drawn
    targets: np.ndarray | None = None  # (K, 3) fixed targets (the lattice)
    path: np.ndarray | None = None  # (P, 3) the preset path
    flow: float = 0.0  # uniform flow along x, in units of v_sp

    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """The box that holds the vessel's cross-section and every track point."""
        pts = np.concatenate(self.tracks + ([self.targets] if self.targets is not None else []))
        low, high = pts.min(axis=0) - 3.0, pts.max(axis=0) + 3.0
        if not isinstance(self.scene.vessel, FreeSpace):
            vlow, vhigh = self.scene.vessel.bounds()
            low, high = np.minimum(low, vlow), np.maximum(high, vhigh)
            low[2], high[2] = max(low[2], vlow[2]), min(high[2], vhigh[2])
        return low, high

    def at(self, t: float, trail: float | None = None) -> tuple[np.ndarray, list[np.ndarray]]:
        """Robot positions at time ``t`` (a finished robot stays where it ended) and their
        trails since ``t - trail`` (since the start if None)."""
        since = -np.inf if trail is None else t - trail
        pos, trails = [], []
        for ts, tr in zip(self.times, self.tracks, strict=True):
            i = max(int(np.searchsorted(ts, t, side="right")) - 1, 0)
            j = min(int(np.searchsorted(ts, since, side="left")), i)
            pos.append(tr[i])
            trails.append(tr[j : i + 1])
        return np.array(pos), trails


def _figure_cases(cfg: DictConfig, source: str) -> tuple[DictConfig, DictConfig]:
    """``params`` and ``cases`` of a figure's config as written (``params.figure_dir``)."""
    node = OmegaConf.load(Path(cfg.params.figure_dir) / f"{source}.yaml")
    return node.params, node.cases


def _figure_case(source: str, case: str, params: DictConfig, cases: DictConfig):
    """A figure case parsed into its schema (Fig. 3: an axis path case, with its vessel length)."""
    node = OmegaConf.to_container(cases[case], resolve=False)
    schema = {"fig2": Fig2Case, "fig3": AxisPathCase, "fig4": Fig4Case, "fig_network": NetworkCase}[source]
    spec = parse_case(case, node, schema)
    if source == "fig3":
        spec = dataclasses.replace(spec, length=float(spec.length or params.length))
    return spec


def _world(source: str, spec, params: DictConfig, rows: pd.DataFrame) -> WorldSpec | None:
    """The world spec of a figure case's plot data ``rows``: its vessel and the map seed the
    rows record (plot data written before they had one: the case's lowest map seed)."""
    if source == "fig2":
        return None
    if "map_seed" in rows and rows.map_seed.notna().any():
        seeds = rows.map_seed.dropna().unique()
        if len(seeds) != 1:
            raise ValueError(f"{source}: a panel's rows come from maps {sorted(seeds)}, not one")
        seed = int(seeds[0])
    else:
        seed = min(case_map_seeds(spec, params))
    if source == "fig_network":
        return world_of(params, spec, seed)
    vessel = spec.vessel() if source == "fig3" else StraightVessel(params.radius, params.length)
    return WorldSpec(vessel, spec.rbc_fraction, seed)


def _tracks(df: pd.DataFrame, stride: int | None, t_c: float, robots: int | None) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Per-robot times and positions of one case's saved rows (in their saved order)."""
    if "robot" not in df:
        df = df.assign(robot=0)  # Fig. 4 keeps one robot per case
    times, tracks = [], []
    for k, (_, r) in enumerate(df.groupby("robot", sort=True)):
        if robots is not None and k >= robots:
            break
        t = r["t"].to_numpy() if "t" in r else np.arange(len(r)) * stride * t_c
        times.append(np.asarray(t, float))
        tracks.append(r[["x", "y", "z"]].to_numpy(float))
    return times, tracks


def build_panels(case: str, spec: MovieCase, cfg: DictConfig) -> list[Panel]:
    """Validate a movie case and gather its panels (maps rebuilt and checked)."""
    p = cfg.params
    if spec.source not in SOURCES:
        raise ConfigError(f"cases.{case}.source", spec.source, f"one of {list(SOURCES)}")
    if len(spec.titles) != len(spec.panels) or not spec.panels:
        raise ConfigError(f"cases.{case}.titles", spec.titles, f"one title for each of the {len(spec.panels)} panels")
    data = read_plot_data(Path(p.data_dir) / spec.source, "trajectories")
    if data.empty:
        raise FileNotFoundError(
            f"no {spec.source} plot data under {p.data_dir}/{spec.source}/plot_data: run `make {spec.source}` first"
        )
    if "t" not in data and spec.step_stride is None:
        what = f"control steps between saved rows ({spec.source} saves no t)"
        raise ConfigError(f"cases.{case}.step_stride", None, what)
    missing = [c for c in spec.panels if c not in set(data.case)]
    if missing:
        known = sorted(set(data.case))
        raise ConfigError(f"cases.{case}.panels", missing, f"cases of {spec.source}: {known}")
    fig_params, fig_cases = _figure_cases(cfg, spec.source)
    panels = []
    for name, title in zip(spec.panels, spec.titles, strict=True):
        source_case = _figure_case(spec.source, name, fig_params, fig_cases)
        if getattr(source_case, "rbc_motion", False):
            # the plot data keep no cell positions over time to replay moving cells with
            raise ConfigError(f"cases.{case}.panels", name, "cases with still RBCs")
        rows = data[data.case == name]
        world = _world(spec.source, source_case, fig_params, rows)
        scene = Scene(FreeSpace()) if world is None else make_scene(world, cfg.paths.scene_dir)
        times, tracks = _tracks(rows, spec.step_stride, float(cfg.physics.t_c), spec.robots)
        points = np.concatenate(tracks)
        blocked = inside_obstacles(scene, points, float(p.position_tolerance))
        if blocked > float(p.max_blocked):
            raise ValueError(
                f"{spec.source} case {name}: {100 * blocked:.1f} % of its saved "
                f"positions lie inside obstacles of the rebuilt map {world.name} "
                f"(over params.max_blocked = {p.max_blocked}): the trajectories "
                "were made on another map; recompute the figure"
            )
        panel = Panel(title, scene, world, times, tracks, _rbcs_near(scene, points, spec))
        if spec.source == "fig2":
            panel.targets, panel.flow = LATTICE, source_case.flow
        elif spec.source == "fig3":
            panel.path = source_case.waypoints(scene.vessel)
        elif spec.source == "fig_network":
            direction = rows.direction.iloc[0]
            panel.path = next(d for d in deliveries(scene, fig_params, world.seed) if d.direction == direction).waypoints
        else:
            panel.path = patrol_path(fig_params).sample(1.0)
        panels.append(panel)
    return panels


def inside_obstacles(scene: Scene, points: np.ndarray, tolerance: float) -> float:
    """Fraction of robot centres ``points`` deeper than ``tolerance`` (a) inside a padded cell
    or the padded wall. A robot centre never enters either, so for the map a trajectory was
    made on this is 0 once ``tolerance`` covers the rounding of the saved positions (0.01 a),
    while on other maps of the same kind it was 9-58 %."""
    pad = ROBOT_RADIUS - tolerance
    inside = scene.vessel.outside(points, pad, -tolerance)
    if scene.n_rbc:
        inside |= rbcs_contain(scene.centres, scene.axes, scene.scales, points, pad)
    return float(inside.mean())


def _rbcs_near(scene: Scene, points: np.ndarray, spec: MovieCase) -> np.ndarray:
    if scene.n_rbc == 0:
        return np.zeros(0, int)
    dist, _ = cKDTree(points).query(scene.centres, distance_upper_bound=spec.rbc_near)
    return np.flatnonzero(np.isfinite(dist))


def _windows(panel: Panel, clock: np.ndarray, height: float) -> np.ndarray:
    """Per frame, the ``[z_low, z_high]`` of a window that follows the robots' median height,
    smoothed over a few frames so the camera does not jitter, kept inside the vessel."""
    centre = np.array([np.median(panel.at(t)[0][:, 2]) for t in clock])
    k = min(9, len(centre))
    padded = np.pad(centre, (k // 2, k - 1 - k // 2), mode="edge")
    centre = np.convolve(padded, np.ones(k) / k, mode="valid")
    low, high = panel.box()
    centre = np.clip(centre, low[2] + height / 2, max(high[2] - height / 2, low[2] + height / 2))
    return np.stack([centre - height / 2, centre + height / 2], axis=1)


class PanelView:
    """One panel's artists: the scene drawn once, the robots, trails and (following the robots)
    the window's limits and wall updated each frame. Keeping the axes, rather than clearing
    and redrawing them, keeps their ticks: making ticks anew was a third of a frame's time."""

    def __init__(self, ax, panel: Panel, spec: MovieCase) -> None:
        self.ax, self.panel, self.spec = ax, panel, spec
        self.follow = spec.window is not None
        low, high = panel.box()
        if self.follow:
            high[2] = low[2] + spec.window
        style_panel(ax, low, high, panel.title, elev=spec.elev, azim=spec.azim)
        clip = self.follow  # what the window leaves out is hidden
        self.wall = [] if self.follow else draw_wall(ax, panel.scene.vessel, low[2], high[2])
        if len(panel.cells):
            draw_rbcs(ax, panel.scene, panel.cells, clip=clip)
        if panel.path is not None:
            ax.plot(*panel.path.T, color="0.5", lw=0.4, ls="--", alpha=0.7, zorder=3, axlim_clip=clip)
        if panel.targets is not None:
            draw_targets(ax, panel.targets, marker="^", size=3.5)
        if panel.flow:
            span = high - low
            start = low + np.array([0.1, 0.9, 0.95]) * span
            ax.quiver(*start, 0.25 * span[0], 0, 0, color="tab:blue", lw=1.2, zorder=4)
            ax.text(
                *(start + np.array([0, 0, 0.03 * span[2]])),
                f"flow {panel.flow:g} v_sp",
                color="tab:blue",
                fontsize=6,
                zorder=4,
            )
        colours = _colours(len(panel.tracks))
        self.trails = Line3DCollection(
            [tr[:1] for tr in panel.tracks], colors=colours, linewidths=0.7, zorder=4, axlim_clip=clip
        )
        ax.add_collection3d(self.trails)
        size = 30.0 if len(panel.tracks) <= 6 else 12.0
        self.robots = draw_robots(ax, [tr[0] for tr in panel.tracks], colours=colours, size=size, clip=clip)[0]

    def update(self, t: float, window: np.ndarray | None) -> None:
        """Move the robots and their trails to time ``t``; follow them with ``window``."""
        if window is not None:
            self.ax.set_zlim(*window)
            for artist in self.wall:
                artist.remove()
            self.wall = draw_wall(self.ax, self.panel.scene.vessel, *window, clip=True)
        pos, trails = self.panel.at(t, self.spec.trail)
        self.trails.set_segments(trails)
        move_points(self.robots, pos, clip=self.follow)


def _legend(panels: list[Panel], spec: MovieCase) -> str:
    """A line under the panels that says what is drawn."""
    parts = ["dots: robots, lines: their paths" + (f" over the last {spec.trail:g} τ" if spec.trail else "")]
    if any(len(pl.cells) for pl in panels):
        parts.append(f"red: the RBCs within {spec.rbc_near:g} a of the paths (rims)")
    if any(not isinstance(pl.scene.vessel, FreeSpace) for pl in panels):
        parts.append("blue-grey: the vessel wall")
    if any(pl.path is not None for pl in panels):
        parts.append("dashed: the preset path")
    if any(pl.targets is not None for pl in panels):
        parts.append("triangles: the targets")
    if spec.window:
        parts.append(f"the view follows the robots up the vessel ({spec.window:g} a window)")
    return "; ".join(parts)


def _colours(n: int) -> list:
    """Robot colours: tab10 for a few robots, evenly spaced along turbo for many."""
    if n <= 10:
        return [colormaps["tab10"](i) for i in range(n)]
    return [colormaps["turbo"](i / (n - 1)) for i in range(n)]


def frame_size(spec: MovieCase, p: DictConfig) -> tuple[int, int]:
    """``(width, height)`` of a movie's frames in pixels."""
    return tuple(int(v) for v in (spec.size or (p.width, p.height)))


def render_movie(path: Path, panels: list[Panel], spec: MovieCase, p: DictConfig) -> dict:
    """Draw the frames and stream them into an H.264 MP4 at ``path``; what was written."""
    width, height = frame_size(spec, p)
    t_end = max(float(ts[-1]) for panel in panels for ts in panel.times)
    n_frames = int(p.frames)
    clock = np.linspace(0.0, t_end, n_frames)
    windows = [_windows(pl, clock, spec.window) if spec.window else None for pl in panels]
    canvas = FrameCanvas(width, height, len(panels))
    hold = int(round(float(p.hold_s) * float(p.fps)))  # the last frame, held

    def write(tmp: Path) -> None:
        writer = imageio_ffmpeg.write_frames(
            str(tmp),
            (width, height),
            fps=float(p.fps),
            codec="libx264",
            quality=float(p.quality),
            macro_block_size=16,
            ffmpeg_log_level="error",
            output_params=["-f", "mp4", "-movflags", "+faststart"],
        )
        writer.send(None)  # start the generator
        views = [PanelView(ax, pl, spec) for ax, pl in zip(canvas.panels, panels, strict=True)]
        canvas.fig.text(0.005, 0.005, _legend(panels, spec), fontsize=6, color="0.3")
        for k, t in enumerate(clock):
            for view, w in zip(views, windows, strict=True):
                view.update(t, None if w is None else w[k])
            canvas.fig.suptitle(f"{spec.title}    t = {t:5.2f} τ", fontsize=8, y=0.99)
            frame = canvas.array()
            for _ in range(1 + (hold if k == n_frames - 1 else 0)):
                writer.send(frame)
        writer.close()
        megabytes = os.path.getsize(tmp) / 2**20
        if megabytes > float(p.max_megabytes):  # checked before the movie replaces the old one
            raise ValueError(
                f"{path.name} would be {megabytes:.2f} MB, over "
                f"params.max_megabytes = {p.max_megabytes}: lower params.quality, "
                "params.frames or the frame size"
            )

    atomic_write(path, write)
    return {"frames": n_frames + hold, "t_end": t_end}


def check_settings(case: str, spec: MovieCase, p: DictConfig) -> None:
    """Raise :class:`ConfigError` naming the key of the first setting out of its range."""
    check_int("params.frames", p.frames, 2)
    check_range("params.fps", p.fps, 0.0, low_inclusive=False)
    check_range("params.hold_s", p.hold_s, 0.0)
    check_range("params.quality", p.quality, 1.0, 10.0)  # imageio-ffmpeg's scale
    check_range("params.max_megabytes", p.max_megabytes, 0.0, low_inclusive=False)
    check_range("params.max_blocked", p.max_blocked, 0.0, 1.0)
    check_range("params.position_tolerance", p.position_tolerance, 0.0, 1.0)
    at = f"cases.{case}"
    if spec.size is not None and (len(spec.size) != 2 or min(spec.size) < 16):
        raise ConfigError(f"{at}.size", spec.size, "[width, height], each >= 16 pixels")
    check_range(f"{at}.rbc_near", spec.rbc_near, 0.0)
    for key in ("window", "trail"):
        if getattr(spec, key) is not None:
            check_range(f"{at}.{key}", getattr(spec, key), 0.0, low_inclusive=False)
    for key in ("robots", "step_stride"):
        if getattr(spec, key) is not None:
            check_int(f"{at}.{key}", getattr(spec, key), 1)


def compute_case(case: str, spec: MovieCase, cfg: DictConfig) -> bool:
    """Render movie ``case`` to ``<out_dir>/<case>.mp4`` from the saved trajectories."""
    p = cfg.params
    out = Path(cfg.out_dir)

    def prepare():
        check_settings(case, spec, p)
        panels = build_panels(case, spec, cfg)
        worlds = [pl.world.to_dict() if pl.world else None for pl in panels]
        record = {
            "spec": dataclasses.asdict(spec),
            "worlds": worlds,
            "params": OmegaConf.to_container(p, resolve=True),
            "provenance": provenance(),
        }
        # the saved trajectories it replays, so a rerun of their figure is never reused past
        record["sources"] = {spec.source: file_hash(Path(p.data_dir) / spec.source / "plot_data" / "trajectories.csv")}

        def compute() -> dict[str, pd.DataFrame]:
            cpu = time.process_time()  # not wall time: that says more of the machine's load
            path = out / f"{case}.mp4"
            made = render_movie(path, panels, spec, p)
            megabytes = os.path.getsize(path) / 2**20
            row = {
                "movie": case,
                "file": path.name,
                "source": spec.source,
                "panels": " | ".join(spec.panels),
                "maps": " | ".join(pl.world.name if pl.world else "free" for pl in panels),
                "robots": sum(len(pl.tracks) for pl in panels),
                "rbcs_drawn": sum(len(pl.cells) for pl in panels),
                "frames": made["frames"],
                "fps": float(p.fps),
                "seconds": made["frames"] / float(p.fps),
                "t_end_tau": made["t_end"],
                "width": frame_size(spec, p)[0],
                "height": frame_size(spec, p)[1],
                "megabytes": megabytes,
                "render_cpu_s": time.process_time() - cpu,
            }
            return {"movie": pd.DataFrame([row])}

        return record, compute

    return run_case(out, case, prepare, reuse=cfg.reuse)


def read_movie(path: Path) -> np.ndarray:
    """All frames of an MP4, ``(n, H, W, 3)`` ``uint8``."""
    return np.stack(list(iio.imiter(path, plugin="FFMPEG")))


def movie_shape(path: Path) -> tuple[int, int, int]:
    """``(frames, height, width)`` of an MP4, counted by ffmpeg without decoding into Python."""
    n, _ = imageio_ffmpeg.count_frames_and_secs(str(path))
    reader = imageio_ffmpeg.read_frames(str(path))
    width, height = next(reader)["size"]  # the first item is the stream's metadata
    reader.close()
    return n, height, width


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """``metrics.csv``: each movie read back (frames and size as written), its maps."""
    out = Path(cfg.out_dir)
    table, failed = finished_cases(out, "movie")
    rows = []
    for r in table.itertuples():
        shape = movie_shape(out / r.file)
        if shape != (r.frames, r.height, r.width):
            raise ValueError(
                f"{r.file} reads back as {shape} (frames, height, width), written as {(r.frames, r.height, r.width)}"
            )
        rows.append(r._asdict())
    metrics = pd.DataFrame(rows).drop(columns=["Index", "case"], errors="ignore")
    return write_metrics(out, metrics, failed)


def plot(cfg: DictConfig) -> None:
    """``movies.png``: two frames of each movie, halfway and at the end of the motion, read back
    from the MP4s."""
    out = Path(cfg.out_dir)
    metrics = pd.read_csv(out / "metrics.csv")
    hold = int(round(float(cfg.params.hold_s) * float(cfg.params.fps)))
    aspect = (metrics.height / metrics.width).to_numpy()
    fig, axes = plt.subplots(
        len(metrics),
        2,
        figsize=(14, 7 * aspect.sum() + 0.5 * len(metrics)),
        gridspec_kw={"height_ratios": aspect},
        layout="constrained",
        squeeze=False,
    )
    for row, r in zip(axes, metrics.itertuples(), strict=True):
        frames = read_movie(out / r.file)
        last = len(frames) - 1 - hold
        for ax, k in zip(row, (last // 2, last), strict=True):
            ax.imshow(frames[k])
            ax.set_axis_off()
            ax.set_title(f"{r.movie}, frame {k + 1} of {len(frames)}", fontsize=9)
    save_figure(fig, out / "movies.png")
