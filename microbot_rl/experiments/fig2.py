"""Fig. 2: the free-space policy.

Cases: ``maps`` (A, B: ``u1, u2`` over targets in the xy plane, robot at the origin facing +x),
``lattice`` (C: the 26 targets ``{-30, 0, 30}^3 \\ 0``, 200 control steps), ``localisation``
(D: target ``(-30, -30, -30)``, distance against time and the hovering radius), and the
lattice under a uniform flow along x (E, F: ``flow`` in units of ``v_sp``). The flow cases use
the plain policy, without the paper's remapping (Eqs. S3, S4 are not public).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from microbot_rl.control.flow import FlowRemapped
from microbot_rl.control.learned import LearnedController
from microbot_rl.control.rollout import rollout
from microbot_rl.evaluation.lowlevel import first_arrival
from microbot_rl.experiments.cases import (
    LATTICE,
    finished_cases,
    run_case,
    trajectories_frame,
    write_metrics,
)
from microbot_rl.experiments.plot_style import plt, save_figure
from microbot_rl.io import atomic_write_csv
from microbot_rl.nav.policy import load_policy
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import FreeSpace


def compute_case(case: str, spec: DictConfig, cfg: DictConfig) -> bool:
    p = cfg.params

    def compute() -> dict[str, pd.DataFrame]:
        policy = load_policy(cfg.policy_dir)
        scene = Scene(FreeSpace())
        flow = (spec.get("flow", 0.0) * policy.physics.v_sp, 0.0, 0.0)
        physics = dataclasses.replace(policy.physics, noise=True, flow=flow)
        controller = LearnedController(policy)
        if spec.get("remap", False):
            controller = FlowRemapped(controller, physics)
        if spec.kind == "maps":
            g = np.linspace(-p.map_extent, p.map_extent, int(p.map_points))
            tx, ty = np.meshgrid(g, g, indexing="ij")
            targets = np.stack([tx.ravel(), ty.ravel(), np.zeros(tx.size)], axis=1)
            n = len(targets)
            pos, ori = np.zeros((n, 3)), np.tile([1.0, 0.0, 0.0], (n, 1))
            voxels = policy.sensor.sense(scene.arrays, pos, ori)
            u = controller.act(pos, ori, voxels, targets)
            return {"maps": pd.DataFrame({"target_x": targets[:, 0], "target_y": targets[:, 1],
                                          "u1": u[:, 0], "u2": u[:, 1]})}  # fmt: skip
        targets = LATTICE if spec.kind == "lattice" else np.array([[-30.0, -30.0, -30.0]])
        targets = np.repeat(targets, int(spec.get("repeats", 1)), axis=0)
        n = len(targets)
        traj = rollout(controller, scene, np.zeros((n, 3)), np.tile([1.0, 0.0, 0.0], (n, 1)),
                       physics, policy.sensor, lambda pos: targets, int(p.steps),
                       seed=int(p.seed))  # fmt: skip
        arrival = first_arrival(traj, targets, 2.0)
        table = pd.DataFrame({
            "target_x": targets[:, 0], "target_y": targets[:, 1], "target_z": targets[:, 2],
            "flow": spec.get("flow", 0.0), "remap": bool(spec.get("remap", False)),
            "arrived": arrival > 0, "arrival_steps": arrival,
            "straight_line_steps": np.linalg.norm(targets, axis=1) / physics.step_length,
        })  # fmt: skip
        return {"traj": trajectories_frame(traj, physics, flow=spec.get("flow", 0.0)),
                "targets": table}  # fmt: skip

    return run_case(Path(cfg.out_dir), case, compute)


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    out = Path(cfg.out_dir)
    targets, failed = finished_cases(out, "targets")
    lattice = targets[targets.case.map(lambda c: cfg.cases[c].kind == "lattice")]
    cols = ["target_x", "target_y", "target_z", "flow", "arrived", "arrival_steps",
            "straight_line_steps", "remap"]  # fmt: skip
    metrics = write_metrics(out, lattice[cols], failed)
    traj, _ = finished_cases(out, "traj")
    loc = traj[traj.case == "localisation"]
    if len(loc):
        d = np.linalg.norm(loc[["x", "y", "z"]].to_numpy() - [-30.0, -30.0, -30.0], axis=1)
        loc = loc.assign(distance=d)
        settled = loc[loc.t >= loc.t.max() / 2]
        radius = float((loc.v_sp / loc.w_max).iloc[0])
        hover = pd.DataFrame([{"mean_distance_after_arrival_a": settled.distance.mean(),
                               "turning_radius_a": radius}])  # fmt: skip
        atomic_write_csv(hover.round(4), out / "hovering.csv")
    arrived = metrics.assign(arrival_steps=metrics.arrival_steps.where(metrics.arrived))
    summary = arrived.groupby(["flow", "remap"]).agg(arrived=("arrived", "mean"),
                                          arrival_steps=("arrival_steps", "mean"))  # fmt: skip
    return summary.reset_index()


def plot(cfg: DictConfig) -> None:
    out = Path(cfg.out_dir)
    maps, _ = finished_cases(out, "maps")
    traj, _ = finished_cases(out, "traj")
    fig = plt.figure(figsize=(16, 8))
    for i, key in enumerate(("u1", "u2")):
        ax = fig.add_subplot(2, 4, i + 1)
        if len(maps):
            piv = maps.pivot_table(index="target_y", columns="target_x", values=key)
            im = ax.pcolormesh(piv.columns, piv.index, piv.values, cmap="RdBu_r", vmin=-1, vmax=1)
            fig.colorbar(im, ax=ax)
        ax.set(title=f"{'AB'[i]}  {key} / w_max (robot at 0 facing +x)", xlabel="target x (a)",
               ylabel="target y (a)")  # fmt: skip
    panels = [("C", "lattice", 3), ("E", "lattice_flow0.5_remap", 5),
              ("F", "lattice_flow0.8_remap", 6), ("F'", "lattice_flow0.8", 7)]  # fmt: skip
    for letter, case, slot in panels:
        g = traj[traj.case == case]
        ax = fig.add_subplot(2, 4, slot, projection="3d")
        for _, r in g.groupby("robot"):
            ax.plot(r.x, r.y, r.z, lw=0.5)
        ax.scatter(*LATTICE.T, marker="^", s=8, color="k")
        ax.set_title(f"{letter}  {case}", fontsize=9)
    loc = traj[traj.case == "localisation"]
    ax = fig.add_subplot(2, 4, 4)
    for _, r in loc.groupby("robot"):
        d = np.linalg.norm(r[["x", "y", "z"]].to_numpy() - [-30.0, -30.0, -30.0], axis=1)
        ax.plot(r.t, d, lw=0.7)
    ax.axhline(1.0, color="k", ls="--", lw=0.7, label="v_sp / w_max")
    ax.set(title="D  localisation at (-30, -30, -30)", xlabel="t (tau)", ylabel="distance (a)")
    ax.legend()
    save_figure(fig, out / "fig2.png", also=("pdf",))
