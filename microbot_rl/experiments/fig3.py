"""Fig. 3: navigation in vessels with RBCs.

Cases, each a Hydra job:

- ``kind: lattice`` (Fig. 3A, B): the 26 targets ``start + {-30, 0, 30}^3 \\ 0`` (those inside
  the lumen) from the vessel centre or near the wall of an R = 50 vessel with a few RBCs;
- ``kind: path`` (Fig. 3C-I): ``n_robots`` robots follow the straight axis path from
  ``z = 1`` to the top of a 500 a vessel (free space, R12/R25 at 10 %, R50 at 5/10 %);
- ``kind: curved`` (Fig. 3J-L): the same along the centreline of a curved vessel.

Metrics: success fraction, speed ratio (fitted slope of the progress along the path against
time, over ``v_sp``), mean time to the end (tau).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig

from microbot_rl.control.follower import PathFollower
from microbot_rl.control.paths import CenterlinePath, StraightPath
from microbot_rl.control.rollout import rollout
from microbot_rl.evaluation.lowlevel import first_arrival
from microbot_rl.evaluation.metrics import progress_slope
from microbot_rl.experiments.cases import (
    LATTICE,
    finished_cases,
    make_controller,
    policy_or_none,
    run_case,
    trajectories_frame,
    write_metrics,
)
from microbot_rl.experiments.plot_style import plt, save_figure
from microbot_rl.world.maps import make_scene
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import CurvedVessel, FreeSpace, StraightVessel


def _vessel(spec: DictConfig):
    if spec.kind == "curved":
        return CurvedVessel(amplitude=spec.amplitude, length=spec.length)
    if spec.radius is None:
        return FreeSpace(extent=spec.length)
    return StraightVessel(spec.radius, spec.length)


def free_point_near(scene: Scene, point: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """``point`` itself if free, else the nearest free point found around it."""
    for radius in np.arange(0.0, 15.0, 0.5):
        cand = point + rng.normal(size=(64, 3)) * radius * (radius > 0)
        free = cand[~scene.blocked(cand)]
        if len(free):
            return free[np.argmin(np.linalg.norm(free - point, axis=1))]
    raise RuntimeError(f"no free point within 15 a of {point.tolist()}")


def compute_case(case: str, spec: DictConfig, cfg: DictConfig) -> bool:
    p = cfg.params

    def compute() -> dict[str, pd.DataFrame]:
        seed = spec.get("scene_seed", p.scene_seed)
        scene = make_scene(WorldSpec(_vessel(spec), spec.rbc_fraction, seed), cfg.paths.scene_dir)
        policy = policy_or_none(cfg.policy_dir if spec.controller == "learned" else None)
        sensor = policy.sensor if policy else instantiate(cfg.sensor)
        physics = dataclasses.replace(policy.physics if policy else instantiate(cfg.physics),
                                      noise=True)  # fmt: skip
        controller = make_controller(spec.controller, scene, physics, policy)
        rng = np.random.default_rng(p.seed)
        cols = {"controller": spec.controller}
        if spec.kind == "lattice":
            start = free_point_near(scene, np.asarray(spec.start, float), rng)
            targets = start + LATTICE
            keep = ~scene.blocked(targets) & ~scene.vessel.outside(targets, 2.0, 2.0)
            targets = targets[keep]
            n = len(targets)
            traj = rollout(controller, scene, np.repeat(start[None], n, 0),
                           np.tile([1.0, 0.0, 0.0], (n, 1)), physics, sensor, lambda pos: targets,
                           int(p.lattice_steps), seed=int(p.seed))  # fmt: skip
            arrival = first_arrival(traj, targets, 2.0)
            t = pd.DataFrame({"robot": np.arange(n), "tx": targets[:, 0], "ty": targets[:, 1],
                              "tz": targets[:, 2], "arrival_step": arrival,
                              "straight_line_steps": np.linalg.norm(targets - start, axis=1)
                              / physics.step_length})  # fmt: skip
            return {"traj": trajectories_frame(traj, physics, **cols), "targets": t}
        if spec.kind == "curved":
            path = CenterlinePath(scene.vessel, 1.0, spec.length - 1.0)
        else:
            path = StraightPath([0.0, 0.0, 1.0], [0.0, 0.0, spec.length - 1.0])
        n = int(spec.get("n_robots", p.n_robots))
        follower = PathFollower(path, spec.get("d_s", p.d_s), n)
        start = free_point_near(scene, follower.samples[0], rng)
        end = follower.samples[-1]
        traj = rollout(
            controller, scene, np.repeat(start[None], n, 0), random_axes(rng, n), physics,
            sensor, follower.targets, int(p.path_steps), seed=int(p.seed),
            done=lambda pos: np.abs(pos[:, 2] - end[2]) < 3.0,
        )  # fmt: skip
        return {"traj": trajectories_frame(traj, physics, **cols)}

    return run_case(Path(cfg.out_dir), case, compute)


def _path_progress(spec: DictConfig, z: np.ndarray) -> np.ndarray:
    """Distance along the path at height ``z`` (arc length of the centreline for curved)."""
    if spec.kind != "curved":
        return z - 1.0
    zz = np.linspace(1.0, spec.length - 1.0, 4001)
    c = CurvedVessel(amplitude=spec.amplitude, length=spec.length).centreline(zz)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(c, axis=0), axis=1))])
    return np.interp(z, zz, s)


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    out = Path(cfg.out_dir)
    traj, failed = finished_cases(out, "traj")
    targets, _ = finished_cases(out, "targets")
    rows = []
    for case, g in traj.groupby("case"):
        spec = cfg.cases[case]
        row = {"case": case, "controller": spec.controller, "R": spec.get("radius"),
               "rbc_fraction": spec.rbc_fraction}  # fmt: skip
        if spec.kind == "lattice":
            tg = targets[targets.case == case]
            ok = tg.arrival_step > 0
            t_c = g.t.max() / g.step.max()
            row.update(n_robots=len(tg), success_fraction=float(ok.mean()),
                       speed_ratio=float((tg.straight_line_steps[ok] / tg.arrival_step[ok]).mean()),
                       mean_time=float(tg.arrival_step[ok].mean() * t_c))  # fmt: skip
        else:
            slopes, times, success = [], [], []
            top = spec.length - 1.0
            for _, r in g.groupby("robot"):
                z = r["z"].to_numpy()
                done = np.abs(z - top) < 3.0
                stop = int(np.argmax(done)) if done.any() else len(z) - 1
                success.append(bool(done.any()))
                slopes.append(progress_slope(r["t"].iloc[: stop + 1],
                                             _path_progress(spec, z[: stop + 1])))  # fmt: skip
                if done.any():
                    times.append(float(r["t"].iloc[stop]))
            row.update(n_robots=g["robot"].nunique(), success_fraction=float(np.mean(success)),
                       speed_ratio=float(np.mean(slopes)) / float(g.v_sp.iloc[0]),
                       mean_time=float(np.mean(times)) if times else np.nan)  # fmt: skip
        rows.append(row)
    cols = ["case", "R", "rbc_fraction", "n_robots", "success_fraction", "speed_ratio",
            "mean_time", "controller"]  # fmt: skip
    return write_metrics(out, pd.DataFrame(rows)[cols], failed)


def plot(cfg: DictConfig) -> None:
    """Draw Fig. 3 from the saved trajectories and metrics only."""
    out = Path(cfg.out_dir)
    traj, _ = finished_cases(out, "traj")
    learned = {c: g for c, g in traj.groupby("case") if cfg.cases[c].controller == "learned"}
    lattice = [c for c in learned if cfg.cases[c].kind == "lattice"]
    paths = [c for c in learned if cfg.cases[c].kind != "lattice"]
    ncol = max(len(paths), 3)
    fig = plt.figure(figsize=(3.2 * ncol, 7))
    for i, c in enumerate(lattice[:2]):
        ax = fig.add_subplot(2, ncol, i + 1, projection="3d")
        for _, r in learned[c].groupby("robot"):
            ax.plot(r.x, r.y, r.z, lw=0.5)
        ax.set_title(f"{'AB'[i]}  {c}", fontsize=8)
    ax_c = fig.add_subplot(2, ncol, 3)
    for k, (c, g) in enumerate(traj.groupby("case")):
        spec = cfg.cases[c]
        if spec.kind == "lattice":
            continue
        ls = {"learned": "-", "direct": "--", "oracle": ":"}[spec.controller]
        prog = g.assign(L=_path_progress(spec, g["z"].to_numpy()))
        mean = prog.groupby("t")["L"].mean()
        ax_c.plot(mean.index, mean.values, ls=ls, lw=0.9, color=f"C{k % 10}", label=c)
    tmax = traj["t"].max()
    ax_c.plot([0, tmax], [0, traj.v_sp.iloc[0] * tmax], "k", lw=0.6, label="v_sp t")
    ax_c.set(xlabel="t (tau)", ylabel="<L> (a)", title="C  mean travelled distance")
    ax_c.legend(fontsize=5)
    for i, c in enumerate(paths):
        ax = fig.add_subplot(2, ncol, ncol + i + 1)
        for _, r in learned[c].groupby("robot"):
            ax.plot(r.x, r.z, lw=0.4)
        ax.set(title=c, xlabel="x (a)", ylabel="z (a)")
        ax.title.set_fontsize(8)
    save_figure(fig, out / "fig3.png", also=("pdf",))
