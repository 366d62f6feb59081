"""Choosing the recovery rule on top of Algorithm 1 on validation maps (never figure maps).

Cases are axis path cases (:class:`~microbot_rl.experiments.path_cases.AxisPathCase`) named
``<vessel>_<rule>``, each with its own ``recovery`` keywords (``false``: plain Algorithm 1).
``aggregate`` tabulates success and speed per vessel and rule (mean over maps, 95 % interval)
and marks the chosen rule, one for every vessel: the highest success averaged over the
vessels, ties (within 0.01) broken by the higher averaged speed. The figure configs'
``params.recovery`` is that rule.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from microbot_rl.experiments.cases import write_metrics
from microbot_rl.experiments.lookahead import METRICS, validation_table
from microbot_rl.experiments.path_cases import AxisPathCase, compute_case
from microbot_rl.experiments.plot_style import plt, save_figure

CASE = AxisPathCase
__all__ = ["CASE", "aggregate", "compute_case", "plot"]


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    out = Path(cfg.out_dir)
    table, failed = validation_table(out, lambda case, rec: dict(zip(("vessel", "rule"), case.split("_", 1), strict=True)))
    overall = table.groupby("rule")[METRICS].mean()
    near = overall[overall.success_fraction >= overall.success_fraction.max() - 0.01]
    table["chosen"] = table.rule == near.speed_ratio.idxmax()
    return write_metrics(out, table, failed)


def plot(cfg: DictConfig) -> None:
    out = Path(cfg.out_dir)
    table = pd.read_csv(out / "metrics.csv")
    rules = list(dict.fromkeys(table.rule))
    vessels = list(dict.fromkeys(table.vessel))
    width = 0.8 / len(rules)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
    for k, rule in enumerate(rules):
        g = table[table.rule == rule].set_index("vessel").reindex(vessels)
        x = np.arange(len(vessels)) + (k - (len(rules) - 1) / 2) * width
        label = rule + (" (chosen)" if g.chosen.any() else "")
        for ax, m in zip(axes, METRICS, strict=True):
            err = np.abs(np.stack([g[m] - g[f"{m}_ci_low"], g[f"{m}_ci_high"] - g[m]]))
            ax.bar(
                x,
                g[m],
                width,
                yerr=np.nan_to_num(err),
                capsize=2,
                color=f"C{k}",
                edgecolor="black" if g.chosen.any() else None,
                label=label,
            )
    for ax in axes:
        ax.set_xticks(np.arange(len(vessels)), vessels)
        ax.set_xlabel("vessel (10 % RBCs)")
    axes[0].set(ylabel="success fraction", ylim=(0, 1.05), title="success on validation maps (mean, 95 % CI)")
    axes[1].set(ylabel="speed along the path / v_sp", title="speed along the path")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right center", fontsize=8, title="rule")
    save_figure(fig, out / "recovery.png")
