"""Fig. S5: the free-space policy in a uniform external flow, remapped and plain.

Each case (:class:`FigS5Case`) sets a uniform flow of ``flow`` v_sp along ``direction`` (x, or
the diagonal (1, 1, 1) / sqrt(3), which has a component along the steering frame's pole e_z)
and drives the robot with the plain still-fluid policy or with it behind
:class:`~microbot_rl.control.flow.FlowRemapped` (the derivation is in that module).
``params.repeats`` copies of the 26 lattice targets of Fig. 2C run from the origin facing +x
for up to ``params.steps`` control steps, until every robot has arrived
(:mod:`~microbot_rl.experiments.lattice`).

Per robot: the first arrival within 2 a (inf-norm), the still-fluid straight-line steps, and
the optimal steps in the flow: the distance over the best ground speed along the straight
line (:func:`~microbot_rl.control.flow.ground_speed`) per control step. The table gives the
arrival fraction, the mean steps of those that arrive, and steps over the flow optimum, each
as the mean over repeats with a 95 % t-interval. Fig. 2E-F (flow along x, 0.5 and 0.8 v_sp)
stay in Fig. 2.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from microbot_rl.control.flow import FlowRemapped, ground_speed
from microbot_rl.control.learned import LearnedController
from microbot_rl.errors import ConfigError, check_range
from microbot_rl.evaluation.metrics import first_arrival
from microbot_rl.experiments.cases import (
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


@dataclass
class FigS5Case:
    """One case of Fig. S5 (keys of ``cases.<name>`` in ``conf/figure/figS5.yaml``)."""

    flow: float  # uniform flow speed, in units of v_sp (< 1: faster flows are uncontrollable)
    direction: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.0])  # flow direction
    remap: bool = False  # FlowRemapped around the policy; False: the plain policy

    def flow_vector(self, case: str, v_sp: float) -> tuple[float, float, float]:
        """The flow velocity (a/tau); raises :class:`ConfigError` for a bad speed or direction."""
        check_range(f"cases.{case}.flow", self.flow, 0.0, 1.0, high_inclusive=False)
        d = np.asarray(self.direction, dtype=np.float64)
        if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) == 0:
            raise ConfigError(f"cases.{case}.direction", self.direction, "three finite numbers, not all zero")
        return tuple(float(v) for v in self.flow * v_sp * d / np.linalg.norm(d))


CASE = FigS5Case


def compute_case(case: str, spec: FigS5Case, cfg: DictConfig) -> bool:
    p = cfg.params

    def prepare():
        repeats, steps, threshold = check_params(p)
        policy = load_policy(cfg.policy_dir)
        flow = spec.flow_vector(case, policy.physics.v_sp)
        physics = dataclasses.replace(policy.physics, noise=True, flow=flow)
        record = case_record(spec, physics, policy.sensor, cfg.policy_dir, seed=int(p.seed), repeats=repeats)

        def compute() -> dict[str, pd.DataFrame]:
            controller = LearnedController(policy)
            if spec.remap:
                controller = FlowRemapped(controller, physics)
            traj, robots = run_lattice(controller, physics, policy.sensor, repeats, steps, int(p.seed), stop_within=threshold)
            targets = robots[["target_x", "target_y", "target_z"]].to_numpy()
            first = first_arrival(traj, targets, threshold)
            g = ground_speed(targets, np.asarray(flow), physics.v_sp)
            with np.errstate(divide="ignore"):
                optimal = np.linalg.norm(targets, axis=1) / (g * physics.t_c)
            robots = robots.assign(
                arrived=first > 0, arrival_steps=np.where(first > 0, first, np.nan), flow_optimal_steps=optimal
            )
            return {"robots": robots, "traj": trajectories_frame(traj, physics)}

        return record, compute

    return run_case(Path(cfg.out_dir), case, prepare, reuse=cfg.reuse)


METRICS = {
    "arrived_fraction": "arrived",
    "arrival_steps": "arrival_steps",
    "steps_over_optimal": "steps_over_optimal",
}


def _direction_name(spec: FigS5Case) -> str:
    """``x``, ``y``, ``z`` or the direction scaled to a largest component of 1, ``(1 1 1)``;
    ``none`` without flow."""
    if spec.flow == 0:
        return "none"
    d = np.asarray(spec.direction, dtype=np.float64)
    d = d / np.abs(d).max()
    named = [k for k, v in zip("xyz", np.eye(3), strict=True) if np.allclose(d, v)]
    return named[0] if named else "(" + " ".join(f"{v:.3g}" for v in d) + ")"


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """``metrics.csv``, a row per case, and the plot data, from the saved cases only."""
    out = Path(cfg.out_dir)
    robots, failed = finished_cases(out, "robots")
    traj, _ = finished_cases(out, "traj")
    spec = {c: FigS5Case(**r["spec"]) for c, r in case_records(out).items()}
    robots = robots.assign(
        flow=robots.case.map(lambda c: spec[c].flow),
        direction=robots.case.map(lambda c: _direction_name(spec[c])),
        remap=robots.case.map(lambda c: spec[c].remap),
        steps_over_optimal=robots.arrival_steps / robots.flow_optimal_steps,
    )
    table = over_repeats(robots, ["case", "direction", "flow", "remap"], METRICS)
    means = robots.groupby("case")[["straight_line_steps", "flow_optimal_steps"]].mean()
    table = table.join(means, on="case").sort_values(["direction", "flow", "remap"])
    write_plot_data(out, "trajectories", lattice_plot_data(traj), 2)
    return write_metrics(out, table, failed)


def plot(cfg: DictConfig) -> None:
    """Draw Fig. S5 from ``plot_data/`` and ``metrics.csv`` only."""
    out = Path(cfg.out_dir)
    traj = read_plot_data(out, "trajectories")
    metrics = pd.read_csv(out / "metrics.csv")
    fig = plt.figure(figsize=(17, 8.5), layout="constrained")
    strongest = metrics[metrics.flow == metrics.flow.max()]
    for k, m in enumerate(strongest.sort_values(["direction", "remap"]).itertuples()):
        if k >= 4:
            break
        ax = fig.add_subplot(2, 4, [1, 2, 5, 6][k], projection="3d")
        how = "remapped" if m.remap else "plain policy"
        draw_lattice(ax, traj[traj.case == m.case], f"{'ABCD'[k]}  flow {m.flow:g} v_sp along {m.direction}, {how}")
    still = metrics[metrics.flow == 0]
    panels = [
        (3, "E", "arrived_fraction", "arrived within 2 a (fraction of 26 targets)"),
        (4, "F", "steps_over_optimal", "first-arrival steps / optimal steps in the flow"),
        ((7, 8), "G", "arrival_steps", "first-arrival steps (mean over arrivals)"),
    ]
    for slot, letter, col, what in panels:
        ax = fig.add_subplot(2, 4, slot)
        k = 0
        for (direction, remap), g in metrics[metrics.flow > 0].groupby(["direction", "remap"]):
            g = pd.concat([still, g]).sort_values("flow")
            err = np.abs(np.stack([g[col] - g[f"{col}_ci_low"], g[f"{col}_ci_high"] - g[col]]))
            ax.errorbar(
                g.flow,
                g[col],
                yerr=np.nan_to_num(err),
                marker="o",
                capsize=3,
                ls="-" if remap else "--",
                color=f"C{k // 2}",
                label=f"along {direction}, {'remapped' if remap else 'plain'}",
            )
            k += 1
        ax.set(xlabel="flow speed v_f / v_sp", ylabel=what, title=f"{letter}  {what}\n(mean over repeats, 95 % CI)")
        if col == "arrived_fraction":
            ax.set_ylim(0, 1.05)
        ax.legend(fontsize=7)
    save_figure(fig, out / "figS5.png", also=("pdf",))
