"""Fig. 2: the free-space policy.

Cases: ``maps`` (A, B: ``u1, u2`` over targets in the xy plane, robot at the origin facing +x),
``lattice`` (C: the 26 targets ``{-30, 0, 30}^3 \\ 0``, 200 control steps), ``localisation``
(D: target ``(-30, -30, -30)``, distance against time and the hovering radius), and the
lattice under a uniform flow along x (E, F: ``flow`` in units of ``v_sp``). The flow cases use
the plain policy, without the paper's remapping (Eqs. S3, S4 are not public).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from microbot_rl.control.flow import FlowRemapped
from microbot_rl.control.learned import LearnedController
from microbot_rl.control.rollout import rollout
from microbot_rl.errors import ConfigError
from microbot_rl.evaluation.metrics import first_arrival, hovering_distance
from microbot_rl.experiments.cases import (
    LATTICE,
    case_record,
    case_records,
    finished_cases,
    read_plot_data,
    run_case,
    trajectories_frame,
    write_metrics,
    write_plot_data,
)
from microbot_rl.experiments.plot_style import label_3d, plt, save_figure
from microbot_rl.io import atomic_write_csv
from microbot_rl.nav.policy import load_policy
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import FreeSpace

KINDS = ("maps", "lattice", "localisation")
LOCALISATION_TARGET = np.array([-30.0, -30.0, -30.0])


@dataclass
class Fig2Case:
    """One case of Fig. 2 (keys of ``cases.<name>`` in ``conf/figure/fig2.yaml``)."""

    kind: str  # maps | lattice | localisation
    repeats: int = 1  # robots per target
    flow: float = 0.0  # uniform flow along x, in units of v_sp
    remap: bool = False  # show the policy the flow-remapped target


CASE = Fig2Case


def compute_case(case: str, spec: Fig2Case, cfg: DictConfig) -> bool:
    p = cfg.params

    def prepare():
        if spec.kind not in KINDS:
            raise ConfigError(f"cases.{case}.kind", spec.kind, f"one of {list(KINDS)}")
        policy = load_policy(cfg.policy_dir)
        physics = dataclasses.replace(policy.physics, noise=True, flow=(spec.flow * policy.physics.v_sp, 0.0, 0.0))
        record = case_record(spec, physics, policy.sensor, cfg.policy_dir, seed=int(p.seed))
        return record, lambda: _compute(spec, policy, physics, p)

    return run_case(Path(cfg.out_dir), case, prepare, reuse=cfg.reuse)


def _compute(spec: Fig2Case, policy, physics, p) -> dict[str, pd.DataFrame]:
    scene = Scene(FreeSpace())
    controller = LearnedController(policy)
    if spec.remap:
        controller = FlowRemapped(controller, physics)
    if spec.kind == "maps":
        g = np.linspace(-p.map_extent, p.map_extent, int(p.map_points))
        tx, ty = np.meshgrid(g, g, indexing="ij")
        targets = np.stack([tx.ravel(), ty.ravel(), np.zeros(tx.size)], axis=1)
        n = len(targets)
        pos, ori = np.zeros((n, 3)), np.tile([1.0, 0.0, 0.0], (n, 1))
        voxels = policy.sensor.sense(scene.arrays, pos, ori)
        u = controller.act(pos, ori, voxels, targets)
        return {"maps": pd.DataFrame({"target_x": targets[:, 0], "target_y": targets[:, 1], "u1": u[:, 0], "u2": u[:, 1]})}
    targets = LATTICE if spec.kind == "lattice" else LOCALISATION_TARGET[None]
    targets = np.repeat(targets, int(spec.repeats), axis=0)
    n = len(targets)
    traj = rollout(
        controller,
        scene,
        np.zeros((n, 3)),
        np.tile([1.0, 0.0, 0.0], (n, 1)),
        physics,
        policy.sensor,
        lambda pos: targets,
        int(p.steps),
        seed=int(p.seed),
    )
    arrival = first_arrival(traj, targets, 2.0)
    table = pd.DataFrame(
        {
            "target_x": targets[:, 0],
            "target_y": targets[:, 1],
            "target_z": targets[:, 2],
            "flow": spec.flow,
            "remap": spec.remap,
            "arrived": arrival > 0,
            "arrival_steps": arrival,
            "straight_line_steps": np.linalg.norm(targets, axis=1) / physics.step_length,
        }
    )
    return {"traj": trajectories_frame(traj, physics, flow=spec.flow), "targets": table}


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    out = Path(cfg.out_dir)
    targets, failed = finished_cases(out, "targets")
    traj, _ = finished_cases(out, "traj")
    maps, _ = finished_cases(out, "maps")
    kinds = {c: r["spec"]["kind"] for c, r in case_records(out).items()}
    lattice = targets[targets.case.map(kinds) == "lattice"]
    cols = ["case", "target_x", "target_y", "target_z", "flow", "remap", "arrived", "arrival_steps", "straight_line_steps"]
    metrics = write_metrics(out, lattice[cols], failed)
    loc = traj[traj.case.map(kinds) == "localisation"]
    loc_targets = targets[targets.case.map(kinds) == "localisation"]
    if len(loc):
        per_robot = []
        for robot, r in loc.groupby("robot"):
            first = int(loc_targets.arrival_steps.iloc[robot])
            if first > 0:
                xyz = r[["x", "y", "z"]].to_numpy()
                per_robot.append(hovering_distance(xyz, LOCALISATION_TARGET, first))
        radius = cfg.physics.v_sp / cfg.physics.w_max
        mean = float(np.mean(per_robot)) if per_robot else np.nan  # no robot arrived
        hover = pd.DataFrame([{"mean_distance_after_arrival_a": mean, "robots": len(per_robot), "turning_radius_a": radius}])
        atomic_write_csv(hover.round(4), out / "hovering.csv")
        d = np.linalg.norm(loc[["x", "y", "z"]].to_numpy() - LOCALISATION_TARGET, axis=1)
        write_plot_data(out, "localisation", loc.assign(distance=d)[["robot", "t", "distance"]])
    if len(maps):
        write_plot_data(out, "maps", maps.drop(columns="case"))
    shown = traj[traj.case.map(kinds) == "lattice"]
    write_plot_data(out, "trajectories", shown[shown.step % 2 == 0][["case", "robot", "x", "y", "z"]], 2)
    arrived = metrics.assign(arrival_steps=metrics.arrival_steps.where(metrics.arrived))
    summary = arrived.groupby(["flow", "remap"]).agg(arrived=("arrived", "mean"), arrival_steps=("arrival_steps", "mean"))
    return summary.reset_index()


def plot(cfg: DictConfig) -> None:
    """Draw Fig. 2 from ``plot_data/`` only: the policy's maps and the localisation on top, the
    3-D lattice panels below."""
    out = Path(cfg.out_dir)
    maps = read_plot_data(out, "maps")
    traj = read_plot_data(out, "trajectories")
    loc = read_plot_data(out, "localisation")
    fig = plt.figure(figsize=(17, 9.5), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[1, 1.05])
    row = top.subplots(1, 3)
    names = {"u1": "in-plane turn u1 (rotation rate / w_max)", "u2": "out-of-plane turn u2 (rotation rate / w_max)"}
    for ax, key, letter in zip(row[:2], ("u1", "u2"), "AB", strict=True):
        if len(maps):
            piv = maps.pivot_table(index="target_y", columns="target_x", values=key)
            im = ax.pcolormesh(piv.columns, piv.index, piv.values, cmap="RdBu_r", vmin=-1, vmax=1)
            top.colorbar(im, ax=ax, label=names[key], shrink=0.9)
        ax.plot(0, 0, marker=">", color="k", ms=7)
        ax.set(
            title=f"{letter}  the policy's {names[key].split(' (')[0]} for a target at "
            "(x, y, 0)\nrobot at the origin facing +x (arrow)",
            xlabel="target x (a)",
            ylabel="target y (a)",
            aspect="equal",
        )
        ax.title.set_fontsize(10)
    _draw_localisation(row[2], loc, cfg.physics.v_sp / cfg.physics.w_max)
    panels = [
        ("C", "lattice", "26 lattice targets, still fluid"),
        ("E", "lattice_flow0.5_remap", "flow 0.5 v_sp along +x, remapped policy"),
        ("F", "lattice_flow0.8_remap", "flow 0.8 v_sp along +x, remapped policy"),
        ("F′", "lattice_flow0.8", "flow 0.8 v_sp along +x, plain policy"),
    ]
    for k, (letter, case, title) in enumerate(panels):
        g = traj[traj.case == case]
        ax = bottom.add_subplot(1, 4, k + 1, projection="3d")
        for _, r in g.groupby("robot"):
            ax.plot(r.x, r.y, r.z, lw=0.5)
        ax.scatter(*LATTICE.T, marker="^", s=10, color="k", depthshade=False, label="targets")
        label_3d(ax, f"{letter}  {title}")
    bottom.axes[0].legend(loc="upper left", fontsize=8, frameon=False)
    save_figure(fig, out / "fig2.png", also=("pdf",))


def _draw_localisation(ax, loc: pd.DataFrame, turning_radius: float) -> None:
    """Fig. 2D: distance to the target against time, with the hovering after arrival zoomed."""
    inset = ax.inset_axes([0.42, 0.4, 0.54, 0.5])
    for _, r in loc.groupby("robot"):
        ax.plot(r.t, r.distance, lw=0.7)
        inset.plot(r.t, r.distance, lw=0.6)
    for a in (ax, inset):
        a.axhline(turning_radius, color="k", ls="--", lw=0.7)
    ax.plot([], [], color="k", ls="--", lw=0.7, label="turning radius v_sp / w_max")
    inset.set(
        ylim=(0, 4 * turning_radius),
        xlim=(1.0, float(loc.t.max()) if len(loc) else 4.0),
        title="after arrival (zoom)",
        xlabel="t (τ)",
        ylabel="distance (a)",
    )
    inset.title.set_fontsize(8)
    inset.tick_params(labelsize=7)
    ax.set(
        title="D  localisation at the target (-30, -30, -30) a, 4 robots", xlabel="t (τ)", ylabel="distance to the target (a)"
    )
    ax.title.set_fontsize(10)
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 0.08), fontsize=8, frameon=False)
