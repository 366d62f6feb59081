"""Fig. 3: navigation in vessels with RBCs, over several maps.

Cases, each a Hydra job (:class:`Fig3Case`):

- ``kind: lattice`` (Fig. 3A, B): the 26 targets ``start + {-30, 0, 30}^3 \\ 0`` (those inside
  the lumen) from the vessel centre or near the wall of an R = 50 vessel with a few RBCs, on
  the first map;
- ``kind: path`` (Fig. 3C-I): ``n_robots`` robots a map follow the straight axis path from
  ``z = 1`` to the top of a 500 a vessel (free space, R12/R25 at 10 %, R50 at 5/10 %);
- ``kind: curved`` (Fig. 3J-L): the same along the centreline of a curved vessel.

Path cases run on every map of ``map_seeds``. Metrics (:mod:`microbot_rl.evaluation.metrics`):
success (:func:`reached_end` within ``end_tolerance``), speed ratio (:func:`speed_ratio`, up to
arrival) and time to the end, first per map, then the mean over maps with a 95 % t-interval
across maps (:mod:`microbot_rl.evaluation.stats`); learned rows also give learned / oracle.
A case with ``rbc_motion: true`` moves the RBCs (``world.rbc_motion`` switched on) on the maps
of its still twin, and its row gives the paired change (:func:`~microbot_rl.experiments.cases.
moving_vs_still`). With ``main_metrics`` set (``conf/figure/fig3_variants.yaml``) the table is
one of variants, each row beside the figure's own (:func:`~microbot_rl.experiments.cases.
beside_main`), and the plot compares them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from microbot_rl.control.learned import LearnedController
from microbot_rl.control.rollout import rollout
from microbot_rl.evaluation.metrics import first_arrival, path_progress
from microbot_rl.evaluation.stats import summarise_over_maps
from microbot_rl.experiments import path_cases
from microbot_rl.experiments.cases import (
    LATTICE,
    case_records,
    configured,
    finished_cases,
    map_of,
    read_plot_data,
    run_case,
    trajectories_frame,
    write_metrics,
    write_plot_data,
)
from microbot_rl.experiments.path_cases import (
    SUCCESS_TRIALS,
    AxisPathCase,
    CaseInputs,
    finish_table,
    free_point_near,
    identity_columns,
)
from microbot_rl.experiments.plot_style import (
    RBC_COLOUR,
    WALL_COLOUR,
    colours,
    draw_rbc_outlines,
    label_3d,
    line_style,
    plot_variants,
    plt,
    rbc_table,
    save_figure,
)
from microbot_rl.world.maps import placed_map
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import CurvedVessel


@dataclass
class Fig3Case(AxisPathCase):
    """One case of Fig. 3 (keys of ``cases.<name>`` in ``conf/figure/fig3.yaml``): an axis path
    case, or ``kind: lattice``, the 26 lattice targets about ``start`` on the first map."""

    KINDS: ClassVar[tuple[str, ...]] = ("lattice", "path", "curved")

    start: list[float] = field(default_factory=lambda: [0.0, 0.0, 50.0])  # lattice start

    def one_map(self) -> bool:
        return self.kind == "lattice" or super().one_map()


def compute_case(case: str, spec: Fig3Case, cfg: DictConfig) -> bool:
    """A path case as :func:`~microbot_rl.experiments.path_cases.compute_case` runs it, or a
    lattice case (trajectories and the targets' arrival steps)."""
    if spec.kind != "lattice":
        return path_cases.compute_case(case, spec, cfg)

    def prepare():
        spec_, inputs, record = path_cases.prepare_axis_case(case, spec, cfg)

        def compute() -> dict[str, pd.DataFrame]:
            frames, targets = [], []
            for world, scene, seed in inputs.maps(cfg.paths.scene_dir):
                rng = np.random.default_rng(seed)
                traj, tg = _lattice(scene, spec_, inputs, rng, int(cfg.params.lattice_steps))
                targets.append(tg.assign(map_seed=world.seed))
                frames.append(trajectories_frame(traj, inputs.physics, map_seed=world.seed))
            return {"traj": pd.concat(frames, ignore_index=True), "targets": pd.concat(targets, ignore_index=True)}

        return record, compute

    return run_case(Path(cfg.out_dir), case, prepare, reuse=cfg.reuse)


def _lattice(scene: Scene, spec: Fig3Case, inputs: CaseInputs, rng: np.random.Generator, steps: int):
    start = free_point_near(scene, np.asarray(spec.start, float), rng)
    targets = start + LATTICE
    targets = targets[~scene.blocked(targets) & ~scene.vessel.outside(targets, 2.0, 2.0)]
    n = len(targets)
    physics = inputs.physics
    traj = rollout(
        LearnedController(inputs.policy),
        scene,
        np.repeat(start[None], n, 0),
        np.tile([1.0, 0.0, 0.0], (n, 1)),
        physics,
        inputs.sensor,
        lambda pos: targets,
        steps,
        seed=int(rng.integers(2**31)),
        rbc_motion=inputs.rbc_motion,
    )
    arrival = first_arrival(traj, targets, 2.0)
    table = pd.DataFrame(
        {
            "robot": np.arange(n),
            "tx": targets[:, 0],
            "ty": targets[:, 1],
            "tz": targets[:, 2],
            "arrival_step": arrival,
            "straight_line_steps": np.linalg.norm(targets - start, axis=1) / physics.step_length,
        }
    )
    return traj, table


def _lattice_per_map(targets: pd.DataFrame, record: dict) -> pd.DataFrame:
    """A lattice case's row: the fraction of targets reached, the straight-line over the
    actual steps to them and the time to them, over the targets reached."""
    ok = targets.arrival_step > 0
    return pd.DataFrame(
        [
            {
                "map_seed": targets.map_seed.iloc[0],
                "n_robots": len(ok),
                "success_fraction": float(ok.mean()),
                "speed_ratio": float((targets.straight_line_steps[ok] / targets.arrival_step[ok]).mean()),
                "mean_time": float(targets.arrival_step[ok].mean() * record["physics"]["t_c"]),
            }
        ]
    )


def _optional(value: float | None) -> float:
    """A vessel size as a float column entry (NaN where the vessel has none)."""
    return np.nan if value is None else float(value)


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """Metrics from the finished cases' saved trajectories (no simulation), and the plot data."""
    out = Path(cfg.out_dir)
    traj, failed = finished_cases(out, "traj")
    traj = configured(traj, cfg.cases)
    targets, _ = finished_cases(out, "targets")
    records = case_records(out)
    rows, specs, maps = [], {}, {}
    metrics = ["success_fraction", "speed_ratio", "mean_time"]
    for case, g in traj.groupby("case"):
        rec = records[case]
        spec = specs[case] = Fig3Case(**rec["spec"])
        if spec.kind == "lattice":
            pm = _lattice_per_map(targets[targets.case == case], rec)
        else:
            pm = path_cases.per_map(g, spec, rec)
        maps[case] = pm
        table = summarise_over_maps(pm.assign(case=case), ["case"], metrics, trials=SUCCESS_TRIALS)
        rows.append(
            {
                "case": case,
                "kind": spec.kind,
                **identity_columns(spec, rec),
                # floats (NaN, not None) even where no row has one: the key of beside_main
                "R": _optional(spec.radius if spec.kind != "curved" else None),
                "R1": _optional(spec.amplitude if spec.kind == "curved" else None),
                "rbc_fraction": spec.rbc_fraction,
                "n_robots": rec["n_robots"],
                "d_s": rec["d_s"],
                **table.iloc[0].drop("case").to_dict(),
            }
        )
    table = finish_table(pd.DataFrame(rows), cfg, specs, maps, WORLD_KEY, ["success_fraction", "speed_ratio"])
    if not cfg.get("main_metrics"):  # the figure's own table: its plot data too
        _plot_data(out, traj, records, cfg.paths.scene_dir)
    return write_metrics(out, table, failed)


WORLD_KEY = ["kind", "R", "R1", "rbc_fraction"]


#: RBCs drawn under a path panel: those within this distance (a) of the projection plane.
SLAB = 8.0


def _plot_data(out: Path, traj: pd.DataFrame, records: dict, scene_dir: str | None) -> None:
    """Decimated trajectories (first map, a few robots), the RBCs under them (that map's cells
    near the drawn plane), both with their ``map_seed``, and mean progress curves."""
    keep, progress, cells = [], [], []
    for case, g in traj.groupby("case"):
        spec = Fig3Case(**records[case]["spec"])
        if spec.recovery or spec.policy is not None:
            continue
        seed = int(g.map_seed.min())
        first = g[g.map_seed == seed]
        if spec.controller == "learned" and not spec.rbc_motion:
            robots = first.robot.unique()[: 26 if spec.kind == "lattice" else 6]
            sub = first[first.robot.isin(robots) & (first.step % 2 == 0)]
            keep.append(sub[["case", "map_seed", "robot", "t", "x", "y", "z"]])
            world = map_of(records[case], seed)
            if world.rbc_fraction > 0:
                scene = placed_map(world, scene_dir)
                table = rbc_table(scene.centres, scene.axes, scene.scales)
                if spec.kind != "lattice":  # near the plane the panel shows
                    table = table[table[_depth(spec.kind)].abs() < SLAB]
                cells.append(table.assign(case=case, map_seed=seed))
        if spec.kind != "lattice":
            samples = spec.waypoints(spec.vessel())
            L = path_progress(g[["x", "y", "z"]].to_numpy(), samples)
            # A map's rollout ends when all its robots are done: they stay at their end.
            wide = g.assign(L=L).pivot_table(index="t", columns=["map_seed", "robot"], values="L")
            wide = wide.ffill()
            per_map = wide.T.groupby(level="map_seed").mean().T  # the spread between maps
            every = (np.arange(len(wide)) % 5) == 0
            progress.append(
                pd.DataFrame(
                    {
                        "case": case,
                        "controller": spec.controller,
                        "rbc_motion": spec.rbc_motion,
                        "t": wide.index[every],
                        "L": wide.mean(axis=1)[every].values,
                        "L_map_min": per_map.min(axis=1)[every].values,
                        "L_map_max": per_map.max(axis=1)[every].values,
                    }
                )
            )
    if keep:  # a subset of the cases may hold no learned, still-RBC path
        write_plot_data(out, "trajectories", pd.concat(keep, ignore_index=True), 2)
    if progress:
        write_plot_data(out, "progress", pd.concat(progress, ignore_index=True), 2)
    if cells:
        write_plot_data(out, "rbcs", pd.concat(cells, ignore_index=True), 2)


def _lateral(kind: str) -> str:
    """The horizontal axis of a path panel: the curved vessels' axis bends in y."""
    return "y" if kind == "curved" else "x"


def _depth(kind: str) -> str:
    """The axis a path panel looks along."""
    return "x" if kind == "curved" else "y"


V_SP = 100.0  # a/tau, only for the optimal-progress reference line
OPTIMAL = {"color": "0.55", "lw": 3.0, "alpha": 0.45, "solid_capstyle": "butt"}
#: Panel order of the path cases (D-J): free space, straight vessels, curved vessels.
WORLD_ORDER = ["free space", "R12, 10 %", "R25, 10 %", "R50, 5 %", "R50, 10 %", "curved R1=5, 10 %", "curved R1=15, 10 %"]


def _world(m) -> str:
    """A readable vessel name from a metrics row."""
    if m.kind == "curved":
        return f"curved R1={m.R1:g}, {100 * m.rbc_fraction:g} %"
    if m.rbc_fraction == 0 and (m.R is None or np.isnan(m.R)):
        return "free space"
    return f"R{m.R:g}, {100 * m.rbc_fraction:g} %"


def _order(name: str) -> int:
    return WORLD_ORDER.index(name) if name in WORLD_ORDER else len(WORLD_ORDER)


def _mean_ci(m, col: str) -> str:
    """``mean [low, high]`` of a metrics row's column (the mean alone with one map)."""
    low, high = getattr(m, f"{col}_ci_low"), getattr(m, f"{col}_ci_high")
    mean = getattr(m, col)
    return f"{mean:.2f}" if np.isnan(low) else f"{mean:.2f} [{low:.2f}, {high:.2f}]"


def plot(cfg: DictConfig) -> None:
    """Draw Fig. 3 from ``plot_data/`` and ``metrics.csv`` only (a table of variants: beside
    the figure's own rows)."""
    out = Path(cfg.out_dir)
    metrics = pd.read_csv(out / "metrics.csv")
    if cfg.get("main_metrics"):
        plot_variants(
            metrics,
            _world,
            ("success_fraction", "speed_ratio"),
            ("success (fraction of robots at the end)", "speed ratio (path speed / v_sp)"),
            "Fig. 3 variants on the figure maps",
            out / f"{cfg.figure_name}.png",
        )
        return
    traj = read_plot_data(out, "trajectories")
    progress = read_plot_data(out, "progress")
    rbcs = read_plot_data(out, "rbcs")
    spec_of = {r.case: r for r in metrics.itertuples()}
    lattice = [c for c in traj.case.unique() if spec_of[c].kind == "lattice"]
    paths = sorted((c for c in traj.case.unique() if spec_of[c].kind != "lattice"), key=lambda c: _order(_world(spec_of[c])))
    ncol = max(len(paths), 5)
    fig = plt.figure(figsize=(2.6 * ncol, 9.6), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[1, 1.15])
    grid = top.add_gridspec(1, 4, width_ratios=[1, 1, 0.08, 3.0])
    for i, c in enumerate(lattice[:2]):
        ax = top.add_subplot(grid[0, i], projection="3d")
        _draw_lattice(ax, traj[traj.case == c], rbcs[rbcs.case == c] if len(rbcs) else rbcs, spec_of[c])
        start = "the vessel centre" if "centre" in c else "near the wall"
        label_3d(ax, f"{'AB'[i]}  lattice targets from {start}\nR50, 2 % RBCs; success {spec_of[c].success_fraction:.2f}")
    _draw_progress(top.add_subplot(grid[0, 3]), top, progress, spec_of)
    for i, c in enumerate(paths):
        ax = bottom.add_subplot(1, ncol, i + 1)
        m = spec_of[c]
        _draw_path_panel(ax, traj[traj.case == c], rbcs[rbcs.case == c] if len(rbcs) else rbcs, m)
        moving = metrics[metrics.still_case == c] if "still_case" in metrics else metrics[:0]
        lines = [
            f"{'DEFGHIJKL'[i]}  {_world(m)}",
            f"success {_mean_ci(m, 'success_fraction')}",
            f"speed {_mean_ci(m, 'speed_ratio')}, {m.n_maps} map{'s' * (m.n_maps > 1)}",
        ]
        lines += [f"moving RBCs: success {r.success_fraction:.2f}, speed {r.speed_ratio:.2f}" for r in moving.itertuples()]
        ax.set_title("\n".join(lines), fontsize=7.5, loc="left")
    bottom.suptitle(
        "D-J  trajectories of 6 robots on the first map (projection; shaded: RBCs "
        f"within {SLAB:g} a of the drawn plane; lines: vessel wall)",
        fontsize=9,
    )
    save_figure(fig, out / "fig3.png", also=("pdf",))


def _draw_lattice(ax, traj: pd.DataFrame, cells: pd.DataFrame, m) -> None:
    """Fig. 3A, B: lattice trajectories in 3-D above the vessel wall and the RBCs' centres."""
    for _, r in traj.groupby("robot"):
        ax.plot(r.x, r.y, r.z, lw=0.6)
    lo = traj[["x", "y", "z"]].min().to_numpy() - 5
    hi = traj[["x", "y", "z"]].max().to_numpy() + 5
    if len(cells):
        near = cells[((cells[["x", "y", "z"]] > lo) & (cells[["x", "y", "z"]] < hi)).all(axis=1)]
        ax.scatter(near.x, near.y, near.z, s=6 * near.s**2, color=RBC_COLOUR, alpha=0.5, depthshade=False, label="RBC centres")
    if not np.isnan(m.R):
        phi = np.linspace(0, 2 * np.pi, 181)
        wall = np.column_stack([m.R * np.cos(phi), m.R * np.sin(phi)])
        inside = ((wall > lo[:2]) & (wall < hi[:2])).all(axis=1)
        for z in (lo[2] + 5, hi[2] - 5):
            ax.plot(*np.where(inside[:, None], wall, np.nan).T, np.full(len(phi), z), color=WALL_COLOUR, lw=0.8)
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]))


def _draw_progress(ax, fig, progress: pd.DataFrame, spec_of: dict) -> None:
    """Fig. 3C: mean progress along the path against time, a colour per vessel and a line
    style per controller, with the spread between maps for the learned controller."""
    worlds = sorted({_world(spec_of[c]) for c in progress.case.unique()}, key=_order)
    colour = colours(worlds)
    for c, g in progress.groupby("case", sort=False):
        m = spec_of[c]
        moving = bool(m.rbc_motion)
        ax.plot(g.t, g.L, ls=line_style(m.controller, moving), lw=1.3 if moving else 1.1, color=colour[_world(m)])
        if m.controller == "learned" and not moving and "L_map_min" in g:
            ax.fill_between(g.t, g.L_map_min, g.L_map_max, color=colour[_world(m)], alpha=0.1, lw=0)
    tmax, lmax = progress.t.max(), progress.L.max()
    ax.plot([0, lmax / V_SP], [0, lmax], **OPTIMAL)
    ax.set(
        xlim=(0, tmax),
        ylim=(0, 1.08 * lmax),
        xlabel="t (τ)",
        ylabel="mean distance along the path ⟨L⟩ (a)",
        title="C  progress along the path (mean over robots and maps; band: spread of the per-map means, learned)",
    )
    ax.title.set_fontsize(9)
    handles = [plt.Line2D([], [], color=colour[w], lw=2, label=w) for w in worlds]
    styles = [("learned", False), ("learned", True), ("direct", False), ("oracle", False)]
    names = {("learned", True): "learned, moving RBCs"}
    shown = {(spec_of[c].controller, bool(spec_of[c].rbc_motion)) for c in progress.case}
    handles += [
        plt.Line2D([], [], color="0.2", ls=line_style(*k), lw=1.2, label=names.get(k, k[0])) for k in styles if k in shown
    ]
    handles.append(plt.Line2D([], [], **OPTIMAL, label="optimal: v_sp t"))
    fig.legend(
        handles=handles,
        loc="outside right upper",
        fontsize=7.5,
        frameon=False,
        title="colour: vessel\nline: controller",
        title_fontsize=8,
    )


def _draw_path_panel(ax, traj: pd.DataFrame, cells: pd.DataFrame, m) -> None:
    """Fig. 3D-J: trajectories projected on the plane of the path, over the RBCs near that
    plane and the vessel wall."""
    lateral = _lateral(m.kind)
    if len(cells):
        draw_rbc_outlines(ax, cells, lateral, "z")
    for _, r in traj.groupby("robot"):
        ax.plot(r[lateral], r.z, lw=0.5)
    z = np.linspace(0, float(traj.z.max()) + 1, 400)
    if m.kind == "path" and not np.isnan(m.R):
        for s in (-1, 1):
            ax.axvline(s * m.R, color=WALL_COLOUR, lw=0.9)
    if m.kind == "curved":
        v = CurvedVessel(amplitude=m.R1, length=float(z[-1]))
        for s in (-1, 1):
            ax.plot(v.centreline(z)[:, 1] + s * v.radius_at(z), z, color=WALL_COLOUR, lw=0.9)
    ax.set(xlabel=f"{lateral} (a)", ylabel="z (a)", ylim=(z[0], z[-1]))
    ax.tick_params(labelsize=7)


CASE = Fig3Case
