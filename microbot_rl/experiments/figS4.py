"""Fig. S4: the free-space policy, trained at turning radius R = v_sp / w_max = 1 a, reused at
R = 2 and 4 a without retraining.

Each case (:class:`FigS4Case`) sets the robot's turning radius ``R`` by its rotation rate,
``w_max = v_sp / R`` (the robot keeps its speed and turns more slowly), and drives it either
with the policy behind :class:`~microbot_rl.control.turning.TurningRescaled` (shown the target
at ``1 / s`` of its offset, ``s = R / 1 a``; the derivation is in that module) or with the
plain policy. ``params.repeats`` copies of the 26 lattice targets of Fig. 2C run from the
origin facing +x for ``params.steps`` control steps (:mod:`~microbot_rl.experiments.lattice`).

Per robot: the first arrival within the test threshold (2 a, inf-norm) and within ``2 s`` a
(the threshold the rescaling maps the trained 2 a onto), the straight-line steps (distance over
the step length ``v_sp t_c``), and the mean distance to the target after the ``2 s`` arrival
(the hovering radius of Fig. S4's localisation, ``~1.4 R`` if the rescaling holds). The table
gives each as the mean over repeats with a 95 % t-interval.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from microbot_rl.control.learned import LearnedController
from microbot_rl.control.turning import TurningRescaled, turning_scale
from microbot_rl.errors import check_range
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
from microbot_rl.experiments.lattice import (
    check_params,
    draw_lattice,
    lattice_plot_data,
    over_repeats,
    run_lattice,
)
from microbot_rl.experiments.plot_style import plt, save_figure
from microbot_rl.nav.policy import load_policy

#: The lattice target whose distance against time the localisation panel shows (robot 0).
LOCALISATION_TARGET = np.array([-30.0, -30.0, -30.0])


@dataclass
class FigS4Case:
    """One case of Fig. S4 (keys of ``cases.<name>`` in ``conf/figure/figS4.yaml``)."""

    turning_radius: float  # R = v_sp / w_max (a); w_max = v_sp / R
    rescale: bool = True  # TurningRescaled around the policy; False: the plain policy


CASE = FigS4Case


def compute_case(case: str, spec: FigS4Case, cfg: DictConfig) -> bool:
    p = cfg.params

    def prepare():
        check_range(f"cases.{case}.turning_radius", spec.turning_radius, 0.0, 100.0, low_inclusive=False)
        repeats, steps, threshold = check_params(p)
        policy = load_policy(cfg.policy_dir)
        trained = policy.physics
        physics = dataclasses.replace(trained, noise=True, w_max=trained.v_sp / spec.turning_radius)
        record = case_record(
            spec,
            physics,
            policy.sensor,
            cfg.policy_dir,
            seed=int(p.seed),
            repeats=repeats,
            trained_turning_radius=trained.turning_radius,
        )

        def compute() -> dict[str, pd.DataFrame]:
            controller = LearnedController(policy)
            if spec.rescale:
                controller = TurningRescaled(controller, trained, physics)
            traj, robots = run_lattice(controller, physics, policy.sensor, repeats, steps, int(p.seed))
            targets = robots[["target_x", "target_y", "target_z"]].to_numpy()
            scaled = threshold * turning_scale(trained, physics)
            first, first_scaled = (first_arrival(traj, targets, t) for t in (threshold, scaled))
            hover = [hovering_distance(traj[:, i], targets[i], a) if a > 0 else np.nan for i, a in enumerate(first_scaled)]
            robots = robots.assign(
                arrived=first > 0,
                arrival_steps=np.where(first > 0, first, np.nan),
                arrived_scaled=first_scaled > 0,
                arrival_steps_scaled=np.where(first_scaled > 0, first_scaled, np.nan),
                hover_distance=hover,
            )
            return {"robots": robots, "traj": trajectories_frame(traj, physics)}

        return record, compute

    return run_case(Path(cfg.out_dir), case, prepare, reuse=cfg.reuse)


METRICS = {
    "arrived_fraction": "arrived",
    "arrival_steps": "arrival_steps",
    "steps_over_straight_line": "steps_over_straight_line",
    "arrived_scaled_fraction": "arrived_scaled",
    "arrival_steps_scaled": "arrival_steps_scaled",
    "hover_distance": "hover_distance",
    "hover_over_R": "hover_over_R",
}


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """``metrics.csv``, a row per case, and the plot data, from the saved cases only."""
    out = Path(cfg.out_dir)
    robots, failed = finished_cases(out, "robots")
    traj, _ = finished_cases(out, "traj")
    records = case_records(out)
    spec = {c: FigS4Case(**r["spec"]) for c, r in records.items()}
    robots = robots.assign(
        turning_radius=robots.case.map(lambda c: spec[c].turning_radius),
        rescale=robots.case.map(lambda c: spec[c].rescale),
        w_max=robots.case.map(lambda c: records[c]["physics"]["w_max"]),
        steps_over_straight_line=robots.arrival_steps / robots.straight_line_steps,
    )
    robots["hover_over_R"] = robots.hover_distance / robots.turning_radius
    by = ["case", "turning_radius", "rescale", "w_max"]
    table = over_repeats(robots, by, METRICS)
    straight = robots.groupby("case").straight_line_steps.mean()
    trained = {c: r["trained_turning_radius"] for c, r in records.items()}
    table = table.assign(
        n_targets=len(LATTICE), straight_line_steps=table.case.map(straight), trained_turning_radius=table.case.map(trained)
    )
    table = table.sort_values(["rescale", "turning_radius"], ascending=[False, True])
    write_plot_data(out, "trajectories", lattice_plot_data(traj), 2)
    loc = traj[traj.robot % len(LATTICE) == 0]  # LATTICE[0] = (-30, -30, -30), each repeat
    d = np.linalg.norm(loc[["x", "y", "z"]].to_numpy() - LOCALISATION_TARGET, axis=1)
    write_plot_data(out, "localisation", loc.assign(distance=d)[["case", "robot", "t", "distance"]])
    return write_metrics(out, table, failed)


def _label(m) -> str:
    return f"R = {m.turning_radius:g} a, {'rescaled' if m.rescale else 'plain policy'}"


def plot(cfg: DictConfig) -> None:
    """Draw Fig. S4 from ``plot_data/`` and ``metrics.csv`` only."""
    out = Path(cfg.out_dir)
    traj = read_plot_data(out, "trajectories")
    loc = read_plot_data(out, "localisation")
    metrics = pd.read_csv(out / "metrics.csv")  # rescaled by R first, then plain by R
    fig = plt.figure(figsize=(17, 8.5), layout="constrained")
    rows = list(metrics.itertuples())
    for k, m in enumerate(rows[:5]):
        ax = fig.add_subplot(2, 4, [1, 2, 3, 5, 6][k], projection="3d")
        draw_lattice(ax, traj[traj.case == m.case], f"{'ABCDE'[k]}  {_label(m)}")
    ax = fig.add_subplot(2, 4, 4)
    for k, m in enumerate(rows):
        g = loc[loc.case == m.case]
        for j, (_, r) in enumerate(g.groupby("robot")):
            ax.plot(r.t, r.distance, lw=0.7, color=f"C{k}", ls="-" if m.rescale else "--", label=_label(m) if j == 0 else None)
    ax.set(
        yscale="log",
        xlabel="t (τ)",
        ylabel="distance to the target (a)",
        title="F  localisation at (-30, -30, -30) a\n(every repeat)",
    )
    ax.legend(fontsize=7)
    panels = [
        (7, "G", "steps_over_straight_line", "first arrival (2 a) / straight-line steps"),
        (8, "H", "hover_over_R", "mean distance after arrival / R"),
    ]
    radii = sorted(metrics.turning_radius.unique())
    for slot, letter, col, what in panels:
        ax = fig.add_subplot(2, 4, slot)
        same = metrics.turning_radius == metrics.trained_turning_radius  # rescaling = identity
        for rescale in (True, False):
            g = metrics[(metrics.rescale == rescale) | same]
            g = g.sort_values("turning_radius")
            err = np.abs(np.stack([g[col] - g[f"{col}_ci_low"], g[f"{col}_ci_high"] - g[col]]))
            ax.errorbar(
                g.turning_radius,
                g[col],
                yerr=np.nan_to_num(err),
                marker="o",
                capsize=3,
                ls="-" if rescale else "--",
                label="rescaled policy" if rescale else "plain policy",
            )
        ax.set(
            xscale="log",
            xlabel="turning radius R = v_sp / w_max (a)",
            ylabel=what,
            title=f"{letter}  {what}\n(mean over repeats, 95 % CI)",
        )
        ax.set_xticks(radii, [f"{r:g}" for r in radii])
        ax.minorticks_off()
        ax.legend(fontsize=7)
    save_figure(fig, out / "figS4.png", also=("pdf",))
