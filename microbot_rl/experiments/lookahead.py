"""Choosing Algorithm 1's look-ahead ``d_s`` per vessel on validation maps (never figure maps).

Cases are axis path cases (:class:`~microbot_rl.experiments.path_cases.AxisPathCase`), one per vessel
and ``d_s``, on validation maps (seeds 2000-2999). ``aggregate`` tabulates success and speed
per vessel and ``d_s`` (mean over maps, 95 % interval) and marks the chosen ``d_s``: the
highest mean success, ties (within 0.02) broken by the higher speed ratio. The figure configs
take their per-vessel ``d_s`` from ``results/lookahead/metrics.csv``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from microbot_rl.evaluation.stats import summarise_over_maps
from microbot_rl.experiments.cases import case_records, finished_cases, write_metrics
from microbot_rl.experiments.path_cases import SUCCESS_TRIALS, AxisPathCase, compute_case, per_map
from microbot_rl.experiments.plot_style import plt, save_figure

CASE = AxisPathCase
METRICS = ["success_fraction", "speed_ratio"]
__all__ = ["CASE", "METRICS", "aggregate", "compute_case", "plot", "validation_table"]


def validation_table(
    out: Path,
    labels: Callable[[str, dict], dict[str, Any]],
) -> tuple[pd.DataFrame, list[str]]:
    """Success and speed ratio per case of a validation study (mean over maps, 95 % interval),
    keyed by the columns ``labels(case, record)`` gives; and the failed cases."""
    traj, failed = finished_cases(out, "traj")
    records = case_records(out)
    rows = []
    for case, g in traj.groupby("case"):
        keys = labels(case, records[case])
        pm = per_map(g, AxisPathCase(**records[case]["spec"]), records[case]).assign(**keys)
        rows.append(summarise_over_maps(pm, list(keys), METRICS, trials=SUCCESS_TRIALS))
    return pd.concat(rows, ignore_index=True).sort_values(list(keys)), failed


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    out = Path(cfg.out_dir)
    table, failed = validation_table(out, lambda case, rec: {"vessel": case.rsplit("_ds", 1)[0], "d_s": rec["d_s"]})
    table["chosen"] = False
    for _, g in table.groupby("vessel"):
        best = g.success_fraction.max()
        near = g[g.success_fraction >= best - 0.02]
        table.loc[near.speed_ratio.idxmax(), "chosen"] = True
    return write_metrics(out, table, failed)


def plot(cfg: DictConfig) -> None:
    out = Path(cfg.out_dir)
    table = pd.read_csv(out / "metrics.csv")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
    for k, (vessel, g) in enumerate(table.groupby("vessel")):
        for ax, m in zip(axes, METRICS, strict=True):
            err = np.abs(np.stack([g[m] - g[f"{m}_ci_low"], g[f"{m}_ci_high"] - g[m]]))
            ax.errorbar(g.d_s, g[m], yerr=np.nan_to_num(err), marker="o", ms=3, capsize=2, color=f"C{k}", label=vessel)
            chosen = g[g.chosen]
            ax.plot(chosen.d_s, chosen[m], "*", ms=12, color=f"C{k}")
    axes[0].set(
        xlabel="look-ahead d_s (a)", ylabel="success fraction", title="success on validation maps (mean, 95 % CI; ★ chosen)"
    )
    axes[1].set(
        xlabel="look-ahead d_s (a)", ylabel="speed along the path / v_sp", title="speed along the path on validation maps"
    )
    axes[0].legend(fontsize=7)
    save_figure(fig, out / "lookahead.png")
