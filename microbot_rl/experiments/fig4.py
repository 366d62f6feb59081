"""Fig. 4: exhaustive patrol of an R = 50 vessel along the multi-helix of Eq. 2.

Per case (RBC fraction x controller): ``n_robots`` robots start on the path's first point and
follow it with Algorithm 1 (``d_s``) until their target is the path's end and they are within
3 a of it. Metrics: elevation speed as a fraction of the optimum (a deterministic robot moving
at ``v_sp`` exactly along the path), and the mean DTW deviation Delta (Eq. 3).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig

from microbot_rl.control.follower import PathFollower
from microbot_rl.control.paths import PatrolPath
from microbot_rl.control.rollout import rollout
from microbot_rl.evaluation.metrics import dtw_deviation, progress_slope
from microbot_rl.experiments.cases import (
    finished_cases,
    make_controller,
    policy_or_none,
    run_case,
    trajectories_frame,
    write_metrics,
)
from microbot_rl.experiments.plot_style import plt, save_figure
from microbot_rl.io import atomic_write_csv
from microbot_rl.world.maps import make_scene
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import StraightVessel

PAPER = {0.0: (0.859, 4.8), 0.05: (0.739, 6.0), 0.10: (0.642, 7.2)}


def patrol_path(p: DictConfig) -> PatrolPath:
    return PatrolPath(p.length - 1.0, r0=p.r0, k1=p.k1, k2=p.k2, k3=p.k3, z_start=1.0)


def compute_case(case: str, spec: DictConfig, cfg: DictConfig) -> bool:
    p = cfg.params

    def compute() -> dict[str, pd.DataFrame]:
        physics = instantiate(cfg.physics)
        world = WorldSpec(StraightVessel(p.radius, p.length), spec.rbc_fraction, p.scene_seed)
        scene = make_scene(world, cfg.paths.scene_dir)
        policy = policy_or_none(cfg.policy_dir if spec.controller == "learned" else None)
        sensor = policy.sensor if policy else instantiate(cfg.sensor)
        physics = dataclasses.replace(policy.physics if policy else physics, noise=True)
        path = patrol_path(p)
        n = int(spec.get("n_robots", p.n_robots))
        follower = PathFollower(path, p.d_s, n)
        start = follower.samples[0]
        starts = np.repeat(start[None], n, axis=0)
        if scene.blocked(starts).any():
            raise RuntimeError(f"the path start {start} is inside an obstacle")
        end = follower.samples[-1]
        rng = np.random.default_rng(p.seed)
        traj = rollout(
            make_controller(spec.controller, scene, physics, policy), scene, starts,
            random_axes(rng, n), physics, sensor, follower.targets, int(p.max_steps),
            seed=int(p.seed),
            done=lambda pos: (follower.index == follower.finished_index)
            & (np.linalg.norm(pos - end, axis=1) < 3.0),
        )  # fmt: skip
        return {"traj": trajectories_frame(traj, physics, rbc_fraction=spec.rbc_fraction,
                                           controller=spec.controller)}  # fmt: skip

    return run_case(Path(cfg.out_dir), case, compute)


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """Metrics from the finished cases' trajectories (no simulation)."""
    p = cfg.params
    out = Path(cfg.out_dir)
    traj, failed = finished_cases(out, "traj")
    path = patrol_path(p)
    samples = path.sample(2.0)
    rise = (samples[-1, 2] - samples[0, 2]) / path.length()  # dz / ds along the path
    rows, devs = [], []
    for (frac, ctrl), g in traj.groupby(["rbc_fraction", "controller"]):
        optimal = float(g.v_sp.iloc[0]) * rise  # a robot at v_sp exactly on the path (a/tau)
        slopes, deviation = [], []
        for robot, r in g.groupby("robot"):
            top = int(np.argmax(r["z"].to_numpy() >= samples[-1, 2] - 3.0)) or len(r)
            r = r.iloc[: max(top, 2)]
            slopes.append(progress_slope(r["t"], r["z"]))
            # Align with the part of the path the robot reached (z rises monotonically on it).
            reached = samples[: max(int(np.searchsorted(samples[:, 2], r["z"].max())), 2)]
            d = dtw_deviation(r[["x", "y", "z"]].to_numpy(), reached)
            deviation.append(d)
            devs.append(pd.DataFrame({"rbc_fraction": frac, "controller": ctrl, "robot": robot,
                                      "z": r["z"].to_numpy(), "deviation_a": d}))  # fmt: skip
        paper = PAPER.get(round(float(frac), 2), (np.nan, np.nan))
        rows.append({
            "rbc_fraction": frac, "controller": ctrl, "n_robots": g["robot"].nunique(),
            "elevation_speed_ratio": float(np.mean(slopes)) / optimal,
            "mean_deviation_a": float(np.mean(np.concatenate(deviation))),
            "paper_elevation_speed_ratio": paper[0] if ctrl == "learned" else np.nan,
            "paper_mean_deviation_a": paper[1] if ctrl == "learned" else np.nan,
        })  # fmt: skip
    atomic_write_csv(pd.concat(devs).round(3), out / "deviation.csv")
    cols = ["rbc_fraction", "elevation_speed_ratio", "mean_deviation_a",
            "paper_elevation_speed_ratio", "paper_mean_deviation_a",
            "controller", "n_robots"]  # fmt: skip
    return write_metrics(out, pd.DataFrame(rows)[cols], failed)


def plot(cfg: DictConfig) -> None:
    """Draw Fig. 4 from ``cases/*.traj.csv``, ``deviation.csv`` and ``metrics.csv``."""
    out = Path(cfg.out_dir)
    traj, _ = finished_cases(out, "traj")
    dev = pd.read_csv(out / "deviation.csv")
    metrics = pd.read_csv(out / "metrics.csv")
    samples = patrol_path(cfg.params).sample(1.0)
    fracs = sorted(traj["rbc_fraction"].unique())
    fig = plt.figure(figsize=(4 * (len(fracs) + 1), 11))
    ax = fig.add_subplot(3, len(fracs) + 1, 1, projection="3d")
    ax.plot(*samples.T, lw=0.6, color="k")
    ax.set_title("A  preset path (Eq. 2)")
    top = fig.add_subplot(3, len(fracs) + 1, len(fracs) + 2)
    top.plot(samples[:, 0], samples[:, 1], lw=0.4, color="k")
    top.set_aspect("equal")
    for i, f in enumerate(fracs):
        r = traj[(traj.rbc_fraction == f) & (traj.controller == "learned") & (traj.robot == 0)]
        if r.empty:
            continue
        ax = fig.add_subplot(3, len(fracs) + 1, i + 2, projection="3d")
        ax.plot(r.x, r.y, r.z, lw=0.6, color=f"C{i}")
        ax.set_title(f"{'BCD'[i] if i < 3 else ''}  {100 * f:.0f} % RBCs")
        t2 = fig.add_subplot(3, len(fracs) + 1, len(fracs) + 3 + i)
        t2.plot(samples[:, 0], samples[:, 1], lw=0.3, color="0.7")
        t2.plot(r.x, r.y, lw=0.4, color=f"C{i}")
        t2.set_aspect("equal")
    ax_e = fig.add_subplot(3, 2, 5)
    ax_f = fig.add_subplot(3, 2, 6)
    for (f, ctrl), g in traj.groupby(["rbc_fraction", "controller"]):
        ls = {"learned": "-", "direct": "--", "oracle": ":"}.get(ctrl, "-.")
        mean = g.groupby("t")["z"].mean()
        ax_e.plot(mean.index, mean.values, ls=ls, color=f"C{fracs.index(f)}",
                  label=f"{100 * f:.0f} % {ctrl}")  # fmt: skip
    for f in fracs:
        d = dev[(dev.rbc_fraction == f) & (dev.controller == "learned")]
        if len(d):
            binned = d.groupby(np.round(d.z / 2) * 2)["deviation_a"].mean()
            ax_f.plot(binned.index, binned.values, lw=0.8, color=f"C{fracs.index(f)}",
                      label=f"{100 * f:.0f} %")  # fmt: skip
    ax_e.set(xlabel="t (tau)", ylabel="elevation z (a)", title="E  elevation vs time")
    ax_e.legend(fontsize=6, ncol=2)
    ax_f.set(xlabel="z (a)", ylabel="Delta (a)", title="F  pointwise deviation (DTW)")
    ax_f.legend(fontsize=7)
    learned = metrics[metrics.controller == "learned"]
    ratios = [f"{r.elevation_speed_ratio:.3f} ({100 * r.rbc_fraction:.0f} %)"
              for r in learned.itertuples()]  # fmt: skip
    fig.suptitle("Fig. 4 patrol, learned: elevation speed / optimal = " + ", ".join(ratios))
    save_figure(fig, out / "fig4.png", also=("pdf",))
