"""Fig. S6: the vessel policy and Algorithm 1 in a uniform external flow, remapped and plain.

Cases are axis path cases (:class:`~microbot_rl.experiments.path_cases.AxisPathCase`, computed
by :func:`microbot_rl.experiments.path_cases.compute_case`): robots follow the axis of an R = 50 vessel
with RBCs from ``z = 1`` to the top with Algorithm 1, in a uniform flow ``flow`` (units of
v_sp) along the axis against the path (``-z``, upstream) or across it (``+x``), the RBCs still
(they drift with the blood; the flow is the robot's extra drift, as in the paper). ``remap``
puts the low-level policy behind :class:`~microbot_rl.control.flow.FlowRemapped`.

Per map (:func:`~microbot_rl.experiments.path_cases.per_map`): success (the path's end within
``end_tolerance`` in ``path_steps``), speed ratio along the path, time to the end; and the
**drift**, the mean offset (a) of the robots from the axis along the cross-flow direction over
the middle half of the path. Physics to compare with: Algorithm 1 keeps the target ``d_s``
away, so a plain pursuer settles where its lateral swimming ``v_sp x / d_s`` cancels the cross
flow, at ``x* = d_s v_x / v_sp`` (``predicted_drift_plain``), and moves along the axis at
``sqrt(v_sp^2 - v_x^2) + v_z`` -- the same speed the remapped robot gets on the axis
(``optimal_speed_ratio``, :func:`~microbot_rl.control.flow.ground_speed`). Numbers are means
over maps with a 95 % t-interval across maps.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from microbot_rl.control.flow import ground_speed
from microbot_rl.errors import ConfigError
from microbot_rl.evaluation.stats import mean_ci, summarise_over_maps
from microbot_rl.experiments import path_cases
from microbot_rl.experiments.cases import (
    case_records,
    finished_cases,
    read_plot_data,
    write_metrics,
    write_plot_data,
)
from microbot_rl.experiments.path_cases import SUCCESS_TRIALS, AxisPathCase, per_map
from microbot_rl.experiments.plot_style import plt, save_figure

CASE = AxisPathCase
AXIS = np.array([0.0, 0.0, 1.0])  # the straight path's direction


def compute_case(case: str, spec: AxisPathCase, cfg: DictConfig) -> bool:
    """Check the flow, then compute the axis path case."""
    if spec.kind != "path":
        raise ConfigError(f"cases.{case}.kind", spec.kind, "'path' (the straight axis path)")
    flow = np.asarray(spec.flow, dtype=np.float64)
    if flow.shape != (3,):
        raise ConfigError(f"cases.{case}.flow", spec.flow, "three numbers (units of v_sp)")
    if not np.all(np.isfinite(flow)) or np.linalg.norm(flow) >= 1.0:
        raise ConfigError(f"cases.{case}.flow", spec.flow, "|flow| < 1 (units of v_sp)")
    return path_cases.compute_case(case, spec, cfg)


def _cross(flow: np.ndarray) -> np.ndarray | None:
    """The unit direction of the flow's component across the axis, None if there is none."""
    across = flow - (flow @ AXIS) * AXIS
    n = np.linalg.norm(across)
    return across / n if n > 1e-12 else None


def drift_per_map(traj: pd.DataFrame, spec: AxisPathCase) -> pd.DataFrame:
    """Per map: the mean offset (a) from the axis along the cross flow over the middle half of
    the path (``NaN`` without a cross flow)."""
    cross = _cross(np.asarray(spec.flow, dtype=np.float64))
    middle = traj[(traj.z > 0.25 * spec.length) & (traj.z < 0.75 * spec.length)]
    rows = []
    for seed, g in middle.groupby("map_seed"):
        offset = np.nan if cross is None else float((g[["x", "y", "z"]].to_numpy() @ cross).mean())
        rows.append({"map_seed": seed, "drift": offset})
    return pd.DataFrame(rows)


def _flow_name(flow: np.ndarray) -> tuple[str, float]:
    speed = float(np.linalg.norm(flow))
    if speed == 0:
        return "none", 0.0
    return ("across" if _cross(flow) is not None else "axis"), speed


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """Metrics from the finished cases' saved trajectories (no simulation), and the plot data."""
    out = Path(cfg.out_dir)
    traj, failed = finished_cases(out, "traj")
    records = case_records(out)
    rows, keep = [], []
    for case, g in traj.groupby("case"):
        rec = records[case]
        spec = AxisPathCase(**rec["spec"])
        pm = per_map(g, spec, rec).merge(drift_per_map(g, spec), on="map_seed")
        metrics = ["success_fraction", "speed_ratio", "mean_time"]
        table = summarise_over_maps(pm.assign(case=case), ["case"], metrics, trials=SUCCESS_TRIALS)
        # the drift is a signed offset: its interval is not clipped at 0
        drift = dict(zip(["drift", "drift_ci_low", "drift_ci_high"], mean_ci(pm.drift), strict=True))
        flow = np.asarray(spec.flow, dtype=np.float64)
        direction, speed = _flow_name(flow)
        cross = _cross(flow)
        rows.append(
            {
                "case": case,
                "R": spec.radius,
                "rbc_fraction": spec.rbc_fraction,
                "flow_direction": direction,
                "flow": speed,
                "remap": spec.remap,
                "n_robots": rec["n_robots"],
                "d_s": rec["d_s"],
                **table.iloc[0].drop("case"),
                **drift,
                "optimal_speed_ratio": float(ground_speed(AXIS, flow, 1.0)),
                "predicted_drift_plain": np.nan if cross is None else rec["d_s"] * float(flow @ cross),
            }
        )
        if direction == "across" and speed == max(np.linalg.norm(np.asarray(r["spec"]["flow"])) for r in records.values()):
            first = g[g.map_seed == g.map_seed.min()]
            first = first[first.robot.isin(first.robot.unique()[:6]) & (first.step % 2 == 0)]
            keep.append(first[["case", "robot", "x", "y", "z"]])
    metrics = pd.DataFrame(rows).sort_values(["rbc_fraction", "flow_direction", "flow", "remap"])
    if keep:
        write_plot_data(out, "trajectories", pd.concat(keep, ignore_index=True), 2)
    return write_metrics(out, metrics, failed)


def plot(cfg: DictConfig) -> None:
    """Draw Fig. S6 from ``plot_data/`` and ``metrics.csv`` only."""
    out = Path(cfg.out_dir)
    traj = read_plot_data(out, "trajectories")
    metrics = pd.read_csv(out / "metrics.csv")
    fig = plt.figure(figsize=(17, 8.5), layout="constrained")
    panels = [
        (1, "A", "success_fraction", "success fraction"),
        (2, "B", "speed_ratio", "speed along the path / v_sp"),
        (3, "C", "drift", "drift across the axis, along the cross flow (a)"),
    ]
    for slot, letter, col, what in panels:
        ax = fig.add_subplot(2, 4, slot)
        groups = metrics[metrics.flow > 0].groupby(["rbc_fraction", "flow_direction", "remap"])
        for k, ((frac, direction, remap), g) in enumerate(groups):
            if g[col].isna().all():
                continue  # no drift without a cross flow
            still = metrics[(metrics.flow == 0) & (metrics.rbc_fraction == frac)]
            g = (g if col == "drift" else pd.concat([still, g])).sort_values("flow")
            err = np.abs(np.stack([g[col] - g[f"{col}_ci_low"], g[f"{col}_ci_high"] - g[col]]))
            ax.errorbar(
                g.flow + 0.006 * (k - 3.5),
                g[col],
                yerr=np.nan_to_num(err),
                marker="o",
                ms=4,
                capsize=2,
                ls="-" if remap else "--",
                color=f"C{k // 2}",
                label=f"{100 * frac:g} %, {direction}, {'remapped' if remap else 'plain'}",
            )
        if col == "success_fraction":
            ax.set_ylim(0, 1.05)
        if col == "speed_ratio":
            ax.set_ylim(0.3, 1.35)  # room for the legend above the lines
            still = metrics[metrics.flow == 0].head(1)
            for direction, g in metrics[metrics.flow > 0].groupby("flow_direction"):
                g = pd.concat([still, g.drop_duplicates("flow")]).sort_values("flow")
                ax.plot(
                    g.flow,
                    g.optimal_speed_ratio,
                    ":",
                    color="k" if direction == "axis" else "0.5",
                    lw=1,
                    label=f"best possible, flow {direction}",
                )
        if col == "drift":
            g = metrics[metrics.flow_direction == "across"].drop_duplicates("flow")
            ax.plot(g.flow, g.predicted_drift_plain, "k:", lw=1, label="plain pursuit, predicted d_s v_x / v_sp")
        ax.set(xlabel="flow speed v_f / v_sp", ylabel=what, title=f"{letter}  {what}\n(mean over maps, 95 % CI)")
        ax.title.set_fontsize(9)
        ax.legend(fontsize=6)
    ax = fig.add_subplot(2, 4, 4)
    ax.axis("off")
    ax.text(
        0,
        0.5,
        "Flow along the axis is against the path (−z, upstream);\n"
        "across it is +x. RBCs are still (they drift with the blood).\n\n"
        "B, dotted: the best speed along the axis in the flow,\n"
        "sqrt(v_sp² − v_x²) + v_z, which the remapped robot on the\n"
        "axis and the plain pursuer at its offset both reach.\n\n"
        "C, dotted: Algorithm 1 keeps the target d_s away, so a plain\n"
        "pursuer settles at x* = d_s v_x / v_sp off the axis.",
        fontsize=9,
    )
    shown = [c for c in metrics.case if c in set(traj.case)] if len(traj) else []
    spec = metrics.set_index("case")
    for k, case in enumerate(shown[:4]):
        m = spec.loc[case]
        ax = fig.add_subplot(2, 4, 5 + k)
        for _, r in traj[traj.case == case].groupby("robot"):
            ax.plot(r.x, r.z, lw=0.5)
        for s in (-1, 1):
            ax.axvline(s * m.R, color="0.3", lw=0.8)
        ax.axvline(0, color="0.6", lw=0.5, ls=":")
        ax.set(
            xlabel="x (a)",
            ylabel="z (a)",
            title=f"{'DEFG'[k]}  R{m.R:g}, {100 * m.rbc_fraction:g} %, flow {m.flow:g} v_sp "
            f"across (+x), {'remapped' if m.remap else 'plain'}\nsuccess "
            f"{m.success_fraction:.2f} ({m.n_maps} maps; map 1, 6 robots)",
        )
        ax.title.set_fontsize(8)
    save_figure(fig, out / "figS6.png", also=("pdf",))
