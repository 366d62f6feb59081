"""Fig. 4: exhaustive patrol of an R = 50 vessel along the multi-helix of Eq. 2, over maps.

Per case (RBC fraction x controller, :class:`Fig4Case`) and per map of ``map_seeds``:
``n_robots`` robots start on the path's first point and follow it with Algorithm 1 (``d_s``;
the oracle follows its planned route) until they are within ``end_tolerance`` of the end.
Metrics (:mod:`microbot_rl.evaluation.metrics`): the elevation speed as a fraction of the
optimum (:func:`elevation_speed_ratio`: a robot moving at ``v_sp`` exactly along the path) and
the mean DTW deviation Delta (Eq. 3, :func:`dtw_deviation` against the part of the path the
robot reached), per map, then the mean over maps with a 95 % t-interval across maps. Case
set-up, moving RBCs (``rbc_motion: true``) and variants (``main_metrics``): the shared
:mod:`microbot_rl.experiments.path_cases`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf

from microbot_rl.evaluation.metrics import (
    dtw_deviation,
    elevation_speed_ratio,
    reached_end,
    reached_part,
)
from microbot_rl.evaluation.stats import summarise_over_maps
from microbot_rl.experiments.cases import (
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
from microbot_rl.experiments.path_cases import PathCase, finish_table, follow_path, identity_columns, resolve
from microbot_rl.experiments.plot_style import (
    RBC_COLOUR,
    WALL_COLOUR,
    colours,
    draw_rbc_outlines,
    draw_tube,
    label_3d,
    line_style,
    plot_variants,
    plt,
    rbc_table,
    save_figure,
)
from microbot_rl.world.maps import placed_map
from microbot_rl.world.paths import PatrolPath
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.vessel import StraightVessel

PAPER = {0.0: (0.859, 4.8), 0.05: (0.739, 6.0), 0.10: (0.642, 7.2)}


@dataclass
class Fig4Case(PathCase):
    """One case of Fig. 4 (keys of ``cases.<name>`` in ``conf/figure/fig4.yaml``): the
    :class:`~microbot_rl.experiments.path_cases.PathCase` keys, in the vessel of ``params``."""


CASE = Fig4Case


def patrol_path(p: DictConfig | dict) -> PatrolPath:
    return PatrolPath(p["length"] - 1.0, r0=p["r0"], k1=p["k1"], k2=p["k2"], k3=p["k3"], z_start=1.0)


def compute_case(case: str, spec: Fig4Case, cfg: DictConfig) -> bool:
    p = cfg.params

    def prepare():
        inputs = resolve(case, spec, cfg, StraightVessel(p.radius, p.length))
        record = inputs.record(params=OmegaConf.to_container(p, resolve=True))

        def compute() -> dict[str, pd.DataFrame]:
            samples = patrol_path(p).sample(0.25)
            frames = []
            for world, scene, seed in inputs.maps(cfg.paths.scene_dir):
                if scene.blocked(samples[:1]).any():
                    raise RuntimeError(f"map {world.name}: the path start is inside an obstacle")
                headings = random_axes(np.random.default_rng(seed), inputs.n_robots)
                traj = follow_path(
                    inputs, scene, samples, samples[0], headings, int(p.max_steps), float(p.end_tolerance), seed
                )
                frames.append(trajectories_frame(traj, inputs.physics, map_seed=world.seed))
            return {"traj": pd.concat(frames, ignore_index=True)}

        return record, compute

    return run_case(Path(cfg.out_dir), case, prepare, reuse=cfg.reuse)


def per_map(traj: pd.DataFrame, record: dict) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Elevation speed ratio and mean deviation a row per map; pointwise deviations."""
    physics = RobotParams(**record["physics"])
    samples = patrol_path(record["params"]).sample(2.0)
    tol = record["params"]["end_tolerance"]
    rows, devs = [], []
    for seed, g in traj.groupby("map_seed"):
        ratios, deviation = [], []
        for robot, r in g.groupby("robot"):
            xyz = r[["x", "y", "z"]].to_numpy()
            hit, step = reached_end(xyz, samples[-1], tol)
            xyz = xyz[: step + 1] if hit else xyz
            ratios.append(elevation_speed_ratio(xyz, samples, physics.t_c, physics.v_sp))
            d = dtw_deviation(xyz, reached_part(samples, xyz))
            deviation.append(d)
            devs.append(pd.DataFrame({"map_seed": seed, "robot": robot, "z": xyz[:, 2], "deviation_a": d}))
        rows.append(
            {
                "map_seed": seed,
                "elevation_speed_ratio": float(np.mean(ratios)),
                "mean_deviation_a": float(np.mean(np.concatenate(deviation))),
            }
        )
    return pd.DataFrame(rows), pd.concat(devs, ignore_index=True)


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """Metrics from the finished cases' trajectories (no simulation), and the plot data."""
    out = Path(cfg.out_dir)
    traj, failed = finished_cases(out, "traj")
    traj = configured(traj, cfg.cases)
    records = case_records(out)
    rows, devs, elevation, examples, cells = [], [], [], [], []
    specs, maps = {}, {}
    for case, g in traj.groupby("case"):
        rec = records[case]
        spec = specs[case] = Fig4Case(**rec["spec"])
        pm, dev = per_map(g, rec)
        maps[case] = pm
        table = summarise_over_maps(pm.assign(case=case), ["case"], ["elevation_speed_ratio", "mean_deviation_a"])
        paper = PAPER.get(round(spec.rbc_fraction, 2), (np.nan, np.nan))
        learned = spec.controller == "learned"
        rows.append(
            {
                "case": case,
                "rbc_fraction": spec.rbc_fraction,
                **identity_columns(spec, rec),
                "n_robots": rec["n_robots"],
                "d_s": rec["d_s"],
                **table.iloc[0].drop("case").to_dict(),
                "paper_elevation_speed_ratio": paper[0] if learned else np.nan,
                "paper_mean_deviation_a": paper[1] if learned else np.nan,
            }
        )
        binned = dev.groupby(np.round(dev.z / 2) * 2)["deviation_a"].mean()
        devs.append(pd.DataFrame({"case": case, "z": binned.index, "deviation_a": binned.values}))
        # A map's rollout ends when all its robots are done: they stay where they ended.
        wide = g.pivot_table(index="t", columns=["map_seed", "robot"], values="z")
        mean_z = wide.ffill().mean(axis=1)
        mean_z = mean_z[(np.arange(len(mean_z)) % 10) == 0]
        elevation.append(pd.DataFrame({"case": case, "t": mean_z.index, "z": mean_z.values}))
        if learned and spec.is_main() and not spec.rbc_motion:
            seed = int(g.map_seed.min())
            first = g[(g.map_seed == seed) & (g.robot == 0) & (g.step % 2 == 0)]
            examples.append(first[["case", "map_seed", "t", "x", "y", "z"]])
            world = map_of(rec, seed)
            if world.rbc_fraction > 0:
                scene = placed_map(world, cfg.paths.scene_dir)
                cells.append(rbc_table(scene.centres, scene.axes, scene.scales).assign(case=case, map_seed=seed))
    columns = ["elevation_speed_ratio", "mean_deviation_a"]
    metrics = finish_table(pd.DataFrame(rows), cfg, specs, maps, ["rbc_fraction"], columns, ["elevation_speed_ratio"])
    if not cfg.get("main_metrics"):  # the figure's own table: its plot data too
        write_plot_data(out, "deviation", pd.concat(devs, ignore_index=True))
        write_plot_data(out, "elevation", pd.concat(elevation, ignore_index=True))
        if examples:
            write_plot_data(out, "trajectories", pd.concat(examples, ignore_index=True), 2)
        if cells:
            write_plot_data(out, "rbcs", pd.concat(cells, ignore_index=True), 2)
    return write_metrics(out, metrics.sort_values(["controller", "rbc_fraction"]), failed)


def _fraction(m) -> str:
    return f"{100 * m.rbc_fraction:.0f} % RBCs"


def _label(m) -> str:
    """A curve's legend entry: fraction and controller (learned among moving RBCs too)."""
    ctrl = "learned, moving RBCs" if m.rbc_motion else m.controller
    return f"{100 * m.rbc_fraction:.0f} %, {ctrl}"


def plot(cfg: DictConfig) -> None:
    """Draw Fig. 4 from ``plot_data/`` and ``metrics.csv`` only (a table of variants: beside
    the figure's own rows)."""
    out = Path(cfg.out_dir)
    metrics = pd.read_csv(out / "metrics.csv")
    if cfg.get("main_metrics"):
        plot_variants(
            metrics,
            _fraction,
            ("elevation_speed_ratio", "mean_deviation_a"),
            ("elevation speed / optimal", "mean DTW deviation Δ (a)"),
            "Fig. 4 variants on the figure maps",
            out / f"{cfg.figure_name}.png",
        )
        return
    examples = read_plot_data(out, "trajectories")
    elevation = read_plot_data(out, "elevation")
    dev = read_plot_data(out, "deviation")
    rbcs = read_plot_data(out, "rbcs")
    main = metrics[metrics["main"]]
    spec = main.set_index("case")
    elevation = elevation[elevation.case.isin(spec.index)]
    dev = dev[dev.case.isin(spec.index)]
    samples = patrol_path(cfg.params).sample(1.0)
    radius, length = float(cfg.params.radius), float(cfg.params.length)
    fracs = sorted(metrics.rbc_fraction.unique())
    colour = colours(fracs)
    ncol = len(fracs) + 1
    fig = plt.figure(figsize=(4.3 * ncol, 13), layout="constrained")
    grid = fig.add_gridspec(3, 2 * ncol, height_ratios=[1.1, 1, 1])
    ax = fig.add_subplot(grid[0, 0:2], projection="3d")
    draw_tube(ax, radius, (0.0, length / 2, length))
    ax.plot(*samples.T, lw=0.6, color="k")
    label_3d(ax, "A  preset path (Eq. 2) in the R50 vessel")
    top = fig.add_subplot(grid[1, 0:2])
    top.add_patch(plt.Circle((0, 0), radius, fill=False, color=WALL_COLOUR, lw=0.9))
    top.plot(samples[:, 0], samples[:, 1], lw=0.4, color="k")
    _top_view(top, radius, "A′  preset path, top view")
    for i, f in enumerate(fracs):
        case = [c for c in examples.case.unique() if c in spec.index and spec.loc[c, "rbc_fraction"] == f]
        if not case:
            continue
        r = examples[examples.case == case[0]]
        cells = rbcs[rbcs.case == case[0]] if len(rbcs) else rbcs
        letter = "BCD"[i] if i < 3 else ""
        ax = fig.add_subplot(grid[0, 2 * i + 2 : 2 * i + 4], projection="3d")
        draw_tube(ax, radius, (0.0, length / 2, length))
        if len(cells):
            ax.scatter(cells.x, cells.y, cells.z, s=1.5 * cells.s**2, color=RBC_COLOUR, alpha=0.35, depthshade=False)
        ax.plot(r.x, r.y, r.z, lw=0.6, color=colour[f])
        label_3d(ax, f"{letter}  learned, {100 * f:.0f} % RBCs (one robot, first map)")
        t2 = fig.add_subplot(grid[1, 2 * i + 2 : 2 * i + 4])
        t2.add_patch(plt.Circle((0, 0), radius, fill=False, color=WALL_COLOUR, lw=0.9))
        if len(cells):
            draw_rbc_outlines(t2, cells, "x", "y", alpha=0.12)
        t2.plot(samples[:, 0], samples[:, 1], lw=0.3, color="0.55")
        t2.plot(r.x, r.y, lw=0.5, color=colour[f])
        shaded = " (RBCs shaded, all heights)" if len(cells) else ""
        _top_view(t2, radius, f"{letter}′  top view, {100 * f:.0f} % RBCs{shaded}")
    ax_e = fig.add_subplot(grid[2, :ncol])
    ax_f = fig.add_subplot(grid[2, ncol:])
    for case, g in elevation.groupby("case"):
        m = next(metrics[metrics.case == case].itertuples())
        ax_e.plot(g.t, g.z, ls=line_style(m.controller, m.rbc_motion), lw=1.1, color=colour[m.rbc_fraction], label=_label(m))
    for case, d in dev.groupby("case"):
        m = next(metrics[metrics.case == case].itertuples())
        if m.controller == "learned":
            ax_f.plot(
                d.z,
                d.deviation_a,
                ls=line_style(m.controller, m.rbc_motion),
                lw=0.9,
                color=colour[m.rbc_fraction],
                label=_label(m),
            )
    optimal = float(samples[-1, 2] - samples[0, 2])
    ax_e.set(
        xlabel="t (τ)",
        ylabel="mean elevation z (a)",
        ylim=(0, 1.05 * length),
        title="E  elevation against time (mean over robots and maps)",
    )
    ax_e.axhline(optimal + samples[0, 2], color="k", lw=0.5, label="end of the path")
    _sorted_legend(ax_e, ncol=2, loc="lower right", bbox_to_anchor=(1.0, 0.16))
    ax_f.set(
        xlabel="z (a)",
        ylabel="Δ (a)",
        ylim=(0, None),
        title="F  pointwise DTW deviation from the path, learned (mean over robots, maps)",
    )
    _sorted_legend(ax_f, ncol=1)
    learned = main[(main.controller == "learned") & ~main.rbc_motion.astype(bool)]
    ratios = [
        f"{_fraction(r)}: {r.elevation_speed_ratio:.2f}"
        + (
            ""
            if np.isnan(r.elevation_speed_ratio_ci_low)
            else f" [{r.elevation_speed_ratio_ci_low:.2f}, {r.elevation_speed_ratio_ci_high:.2f}]"
        )
        for r in learned.sort_values("rbc_fraction").itertuples()
    ]
    fig.suptitle(
        "Fig. 4  patrol of an R50 vessel; learned elevation speed / optimal, mean [95 % CI] over maps: " + ", ".join(ratios),
        fontsize=11,
    )
    save_figure(fig, out / "fig4.png", also=("pdf",))


def _top_view(ax, radius: float, title: str) -> None:
    lim = 1.08 * radius
    ax.set(aspect="equal", xlim=(-lim, lim), ylim=(-lim, lim), xlabel="x (a)", ylabel="y (a)")
    ax.set_title(title, fontsize=9)


def _sorted_legend(ax, ncol: int, **where) -> None:
    """The legend in order of RBC fraction (labels start with it), then controller."""
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(
        range(len(labels)),
        key=lambda k: (float(labels[k].split(" %")[0]) if " %" in labels[k] else -1, labels[k]),
    )
    ax.legend([handles[k] for k in order], [labels[k] for k in order], fontsize=7.5, ncol=ncol, **where)
