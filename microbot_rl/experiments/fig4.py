"""Fig. 4: exhaustive patrol of an R = 50 vessel along the multi-helix of Eq. 2, over maps.

Per case (RBC fraction x controller, :class:`Fig4Case`) and per map of ``map_seeds``:
``n_robots`` robots start on the path's first point and follow it with Algorithm 1 (``d_s``;
the oracle follows its planned route) until they are within ``end_tolerance`` of the end.
Metrics (:mod:`microbot_rl.evaluation.metrics`): the elevation speed as a fraction of the
optimum (:func:`elevation_speed_ratio`: a robot moving at ``v_sp`` exactly along the path) and
the mean DTW deviation Delta (Eq. 3, :func:`dtw_deviation` against the part of the path the
robot reached), per map, then the mean over maps with a 95 % t-interval across maps.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from microbot_rl.control.paths import PatrolPath
from microbot_rl.control.rollout import rollout
from microbot_rl.errors import ConfigError
from microbot_rl.evaluation.metrics import (
    dtw_deviation,
    elevation_speed_ratio,
    reached_end,
    reached_part,
)
from microbot_rl.evaluation.stats import summarise_over_maps
from microbot_rl.experiments.cases import (
    case_record,
    case_records,
    drivers,
    finished_cases,
    policy_for,
    read_plot_data,
    run_case,
    trajectories_frame,
    write_metrics,
    write_plot_data,
)
from microbot_rl.experiments.plot_style import CONTROLLER_STYLE, plt, save_figure
from microbot_rl.world.maps import make_scene
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import StraightVessel

PAPER = {0.0: (0.859, 4.8), 0.05: (0.739, 6.0), 0.10: (0.642, 7.2)}


@dataclass
class Fig4Case:
    """One case of Fig. 4 (keys of ``cases.<name>`` in ``conf/figure/fig4.yaml``)."""

    rbc_fraction: float
    controller: str = "learned"
    n_robots: int | None = None  # robots a map; None: params.n_robots
    d_s: float | None = None  # None: params.d_s
    map_seeds: list[int] | None = None  # None: params.map_seeds
    recovery: bool = False  # Algorithm 1 with the recovery rule (params.recovery)
    policy: str | None = None  # a policy directory for this case; None: policy_dir


CASE = Fig4Case


def patrol_path(p: DictConfig | dict) -> PatrolPath:
    return PatrolPath(p["length"] - 1.0, r0=p["r0"], k1=p["k1"], k2=p["k2"], k3=p["k3"],
                      z_start=1.0)  # fmt: skip


def compute_case(case: str, spec: Fig4Case, cfg: DictConfig) -> bool:
    p = cfg.params

    def prepare():
        seeds = [int(s) for s in (spec.map_seeds or p.map_seeds)]
        if spec.rbc_fraction == 0:
            seeds = seeds[:1]
        lo, hi = p.get("seed_range", (3000, 6999))
        bad = [s for s in seeds if not lo <= s <= hi]
        if bad:
            raise ConfigError(f"cases.{case}.map_seeds", bad, f"map seeds in [{lo}, {hi}]")
        policy_dir = spec.policy or cfg.policy_dir
        policy = policy_for(spec.controller, policy_dir)
        sensor = policy.sensor if policy else instantiate(cfg.sensor)
        physics = dataclasses.replace(policy.physics if policy else instantiate(cfg.physics),
                                      noise=True)  # fmt: skip
        worlds = [WorldSpec(StraightVessel(p.radius, p.length), spec.rbc_fraction, s)
                  for s in seeds]  # fmt: skip
        n = int(spec.n_robots or p.n_robots)
        d_s = float(spec.d_s or p.d_s)
        params = OmegaConf.to_container(p, resolve=True)
        record = case_record(spec, physics, sensor, policy_dir,
                             worlds=[w.to_dict() for w in worlds], n_robots=n, d_s=d_s,
                             params=params)  # fmt: skip

        def compute() -> dict[str, pd.DataFrame]:
            samples = patrol_path(p).sample(0.25)
            oracle = params["oracle"]
            tol = float(p.end_tolerance)
            frames = []
            for k, world in enumerate(worlds):
                scene = make_scene(world, cfg.paths.scene_dir)
                starts = np.repeat(samples[:1], n, axis=0)
                if scene.blocked(starts).any():
                    raise RuntimeError(f"map {world.name}: the path start is inside an obstacle")
                rule = params["recovery"] if spec.recovery else None
                low, high = drivers(spec.controller, scene, physics, policy, samples, n, d_s,
                                    oracle, rule)  # fmt: skip
                rng = np.random.default_rng(int(p.seed) + k)
                traj = rollout(low, scene, starts, random_axes(rng, n), physics, sensor,
                               high.targets, int(p.max_steps), seed=int(p.seed) + k,
                               done=lambda pos, h=high: h.at_end(pos, tol))  # fmt: skip
                frames.append(trajectories_frame(traj, physics, map_seed=world.seed))
            return {"traj": pd.concat(frames, ignore_index=True)}

        return record, compute

    return run_case(Path(cfg.out_dir), case, prepare)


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
            devs.append(pd.DataFrame({"map_seed": seed, "robot": robot, "z": xyz[:, 2],
                                      "deviation_a": d}))  # fmt: skip
        rows.append({"map_seed": seed, "elevation_speed_ratio": float(np.mean(ratios)),
                     "mean_deviation_a": float(np.mean(np.concatenate(deviation)))})  # fmt: skip
    return pd.DataFrame(rows), pd.concat(devs, ignore_index=True)


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """Metrics from the finished cases' trajectories (no simulation), and the plot data."""
    out = Path(cfg.out_dir)
    traj, failed = finished_cases(out, "traj")
    records = case_records(out)
    rows, devs, elevation, examples = [], [], [], []
    for case, g in traj.groupby("case"):
        rec = records[case]
        spec = Fig4Case(**rec["spec"])
        pm, dev = per_map(g, rec)
        table = summarise_over_maps(pm.assign(case=case), ["case"],
                                    ["elevation_speed_ratio", "mean_deviation_a"])  # fmt: skip
        paper = PAPER.get(round(spec.rbc_fraction, 2), (np.nan, np.nan))
        learned = spec.controller == "learned"
        rows.append({"case": case, "rbc_fraction": spec.rbc_fraction,
                     "controller": spec.controller, "recovery": spec.recovery,
                     "policy": (rec["policy"] or {}).get("path"),
                     "main": not spec.recovery and spec.policy is None,
                     "n_robots": rec["n_robots"], "d_s": rec["d_s"],
                     **table.iloc[0].drop("case").to_dict(),
                     "paper_elevation_speed_ratio": paper[0] if learned else np.nan,
                     "paper_mean_deviation_a": paper[1] if learned else np.nan})  # fmt: skip
        binned = dev.groupby(np.round(dev.z / 2) * 2)["deviation_a"].mean()
        devs.append(pd.DataFrame({"case": case, "z": binned.index, "deviation_a": binned.values}))
        # A map's rollout ends when all its robots are done: they stay where they ended.
        wide = g.pivot_table(index="t", columns=["map_seed", "robot"], values="z")
        mean_z = wide.ffill().mean(axis=1)
        mean_z = mean_z[(np.arange(len(mean_z)) % 10) == 0]
        elevation.append(pd.DataFrame({"case": case, "t": mean_z.index, "z": mean_z.values}))
        if learned and not spec.recovery and spec.policy is None:
            first = g[(g.map_seed == g.map_seed.min()) & (g.robot == 0) & (g.step % 2 == 0)]
            examples.append(first[["case", "t", "x", "y", "z"]])
    metrics = pd.DataFrame(rows)
    oracle = metrics[metrics.controller == "oracle"].set_index("rbc_fraction")
    ref = metrics.rbc_fraction.map(oracle["elevation_speed_ratio"]) if len(oracle) else np.nan
    metrics["elevation_speed_ratio_vs_oracle"] = np.where(
        metrics.controller == "oracle", np.nan, metrics.elevation_speed_ratio / ref
    )
    write_plot_data(out, "deviation", pd.concat(devs, ignore_index=True))
    write_plot_data(out, "elevation", pd.concat(elevation, ignore_index=True))
    if examples:
        write_plot_data(out, "trajectories", pd.concat(examples, ignore_index=True), 2)
    return write_metrics(out, metrics.sort_values(["controller", "rbc_fraction"]), failed)


def plot(cfg: DictConfig) -> None:
    """Draw Fig. 4 from ``plot_data/`` and ``metrics.csv`` only."""
    out = Path(cfg.out_dir)
    metrics = pd.read_csv(out / "metrics.csv")
    examples = read_plot_data(out, "trajectories")
    elevation = read_plot_data(out, "elevation")
    dev = read_plot_data(out, "deviation")
    # The figure shows the figure policy and the baselines; variants are rows of the table.
    main = metrics[metrics["main"]]
    spec = main.set_index("case")
    elevation = elevation[elevation.case.isin(spec.index)]
    dev = dev[dev.case.isin(spec.index)]
    samples = patrol_path(cfg.params).sample(1.0)
    fracs = sorted(metrics.rbc_fraction.unique())
    ncol = len(fracs) + 1
    fig = plt.figure(figsize=(4.2 * ncol, 12), layout="constrained")
    grid = fig.add_gridspec(3, 2 * ncol)
    ax = fig.add_subplot(grid[0, 0:2], projection="3d")
    ax.plot(*samples.T, lw=0.6, color="k")
    ax.set(title="A  preset path (Eq. 2)", xlabel="x (a)", ylabel="y (a)", zlabel="z (a)")
    top = fig.add_subplot(grid[1, 0:2])
    top.plot(samples[:, 0], samples[:, 1], lw=0.4, color="k")
    top.set(aspect="equal", xlabel="x (a)", ylabel="y (a)", title="preset path, top view")
    for i, f in enumerate(fracs):
        case = [c for c in examples.case.unique()
                if c in spec.index and spec.loc[c, "rbc_fraction"] == f]  # fmt: skip
        if not case:
            continue
        r = examples[examples.case == case[0]]
        ax = fig.add_subplot(grid[0, 2 * i + 2 : 2 * i + 4], projection="3d")
        ax.plot(r.x, r.y, r.z, lw=0.6, color=f"C{i}")
        ax.set(xlabel="x (a)", ylabel="y (a)", zlabel="z (a)",
               title=f"{'BCD'[i] if i < 3 else ''}  learned, {100 * f:.0f} % RBCs")  # fmt: skip
        t2 = fig.add_subplot(grid[1, 2 * i + 2 : 2 * i + 4])
        t2.plot(samples[:, 0], samples[:, 1], lw=0.3, color="0.7")
        t2.plot(r.x, r.y, lw=0.4, color=f"C{i}")
        t2.set(aspect="equal", xlabel="x (a)", ylabel="y (a)", title="top view")
    ax_e = fig.add_subplot(grid[2, :ncol])
    ax_f = fig.add_subplot(grid[2, ncol:])
    for case, g in elevation.groupby("case"):
        f, ctrl = spec.loc[case, "rbc_fraction"], spec.loc[case, "controller"]
        ax_e.plot(g.t, g.z, ls=CONTROLLER_STYLE.get(ctrl, "-."), color=f"C{fracs.index(f)}",
                  label=f"{100 * f:.0f} % {ctrl}")  # fmt: skip
    for case, d in dev.groupby("case"):
        f, ctrl = spec.loc[case, "rbc_fraction"], spec.loc[case, "controller"]
        if ctrl == "learned":
            ax_f.plot(d.z, d.deviation_a, lw=0.8, color=f"C{fracs.index(f)}",
                      label=f"{100 * f:.0f} % RBCs")  # fmt: skip
    ax_e.set(xlabel="t (τ)", ylabel="mean elevation z (a)",
             title="E  elevation against time (mean over robots and maps)")  # fmt: skip
    ax_e.legend(fontsize=7, ncol=3)
    ax_f.set(xlabel="z (a)", ylabel="Δ (a)", title="F  pointwise DTW deviation, learned")
    ax_f.legend(fontsize=7)
    learned = main[main.controller == "learned"].sort_values("rbc_fraction")
    ratios = [f"{r.elevation_speed_ratio:.2f} [{r.elevation_speed_ratio_ci_low:.2f}, "
              f"{r.elevation_speed_ratio_ci_high:.2f}] ({100 * r.rbc_fraction:.0f} %)"
              for r in learned.itertuples()]  # fmt: skip
    fig.suptitle("Fig. 4 patrol, learned: elevation speed / optimal (mean [95 % CI] over maps) = "
                 + ", ".join(ratios))  # fmt: skip
    save_figure(fig, out / "fig4.png", also=("pdf",))
