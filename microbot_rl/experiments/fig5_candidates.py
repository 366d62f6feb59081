"""Fig. 5's measure for candidate policies, with the states behind RBCs in rows of their own.

Issue 20's target is ``Spearman(V, V_est) >= 0.7`` among the states behind RBCs (toy and R50),
where a stateless critic cannot tell "pressed against a cell" from "about to pass it". Each
case is a Fig. 5 case (:class:`~microbot_rl.experiments.fig5.Fig5Case`) that names its
``policy``, computed by :func:`microbot_rl.experiments.fig5.compute_case` with Fig. 5's own
params, seeds and states (``conf/figure/fig5_candidates.yaml`` reads ``fig5.yaml``), without
the t-SNE embedding: the figure policy's rows over all states equal Fig. 5's
``results/fig5/metrics.csv``, and Fig. 5's own outputs are never written. The states are
sampled, with no past: a policy with motion memory reads the history of an episode's first
step (:func:`~microbot_rl.evaluation.value.start_history`, nothing remembered), so these rows
ask what its critic knows from the sensor alone; what the held-states study
(:mod:`microbot_rl.experiments.held`) measures along real trajectories is the other half.

``metrics.csv``: per case, ``states`` (``all``; ``behind_rbcs``: the detour the RBCs force is
more than ``params.detour_min``, the states Fig. 5C draws apart), orientation treatment and
estimate, Fig. 5's correlations (the toy: bootstrap over its states; a vessel: per map, the
mean over maps with a t-interval). ``fig5_candidates.png`` draws the Spearman correlations
from that table.

The ablation runs ship without weights (``results/ablation/<name>/``): a case whose policy has
none keeps its committed rows (and says so, naming the directory and how to train it); one
with neither stops the aggregate stage.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from microbot_rl.errors import CheckpointError
from microbot_rl.experiments import fig5
from microbot_rl.experiments.cases import case_records, finished_cases, write_metrics
from microbot_rl.experiments.plot_style import plt, save_figure
from microbot_rl.experiments.results_page import CRITIC_TARGET
from microbot_rl.nav.policy import has_weights, missing_weights

CASE = fig5.Fig5Case
#: Rows of a case: over all its states, and over those behind RBCs.
STATES = ("all", "behind_rbcs")
HEAD = ["case", "policy", "kind", "states", "orientation", "n_orientations", "estimate"]


def _policy_dir(spec: fig5.Fig5Case | dict, cfg: DictConfig) -> str:
    policy = spec["policy"] if isinstance(spec, dict) else spec.policy
    return str(policy or cfg.policy_dir)


def compute_case(case: str, spec: fig5.Fig5Case, cfg: DictConfig) -> bool:
    policy = _policy_dir(spec, cfg)
    if not has_weights(policy):
        print(f"fig5 candidate {case}: {missing_weights(policy)}; its committed rows are kept")
        return True
    return fig5.compute_case(case, spec, cfg)


def committed_rows(cfg: DictConfig, done: set[str]) -> dict[str, pd.DataFrame]:
    """The committed ``metrics.csv`` rows of each case not run here whose policy has no
    weights, by case.

    :raises CheckpointError: naming the policy directory and how to train it, for such a case
        without committed rows
    """
    out = Path(cfg.out_dir)
    absent = [c for c in cfg.cases if c not in done and not has_weights(_policy_dir(cfg.cases[c], cfg))]
    if not absent:
        return {}
    metrics = pd.read_csv(out / "metrics.csv") if (out / "metrics.csv").is_file() else pd.DataFrame(columns=["case"])
    kept = {}
    for case in absent:
        why = missing_weights(_policy_dir(cfg.cases[case], cfg))
        rows = metrics[metrics.case == case]
        if rows.empty:
            raise CheckpointError(f"fig5 candidate {case}: {why}; {out} has no committed rows for it")
        print(f"fig5 candidate {case}: committed rows kept ({why})")
        kept[case] = rows
    return kept


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """``metrics.csv``: Fig. 5's correlation rows per case, over all states and behind RBCs."""
    out = Path(cfg.out_dir)
    states, failed = finished_cases(out, "states")
    records = case_records(out)
    done = set(states.case) if len(states) else set()
    kept = committed_rows(cfg, done)
    tables = []
    for case in [c for c in cfg.cases if c in done or c in kept]:  # the config's order
        if case in kept:
            tables.append(kept[case])
            continue
        g, rec = states[states.case == case], records[case]
        behind = g.detour > float(rec["params"]["detour_min"])
        key = {"case": case, "policy": Path(rec["policy"]["path"]).name, "kind": rec["spec"]["kind"]}
        rows = [
            {**key, "states": name, **row}
            for name, part in zip(STATES, (g, g[behind]), strict=True)
            for row in fig5.correlation_rows(part, rec)
        ]
        tables.append(pd.DataFrame(rows))
    metrics = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame(columns=HEAD)
    numbers = [f"{n}{k}" for n in fig5.CORRELATIONS for k in ("", "_ci_low", "_ci_high")]
    columns = [*HEAD, "n_maps", "n_states", *numbers, "interval"]
    return write_metrics(out, metrics[columns], failed)


def plot(cfg: DictConfig) -> None:
    """Spearman(V, V_est) of each candidate, all states and behind RBCs, one panel per world
    (sampled headings, the shortest-path estimate), with the issue's target among those behind
    (:data:`~microbot_rl.experiments.results_page.CRITIC_TARGET`)."""
    out = Path(cfg.out_dir)
    metrics = pd.read_csv(out / "metrics.csv")
    shown = metrics[(metrics.orientation == "sampled") & (metrics.estimate == "shortest_path")]
    kinds = list(dict.fromkeys(shown.kind))
    fig, axes = plt.subplots(1, len(kinds), figsize=(5.2 * len(kinds), 4.2), layout="constrained", squeeze=False)
    for ax, kind in zip(axes[0], kinds, strict=True):
        rows = shown[shown.kind == kind]
        policies = list(dict.fromkeys(rows.policy))
        x = np.arange(len(policies))
        for j, (name, colour) in enumerate((("all", "0.6"), ("behind_rbcs", "C1"))):
            part = rows[rows.states == name].set_index("policy").reindex(policies)
            m = part.spearman
            err = np.abs(np.stack([m - part.spearman_ci_low, part.spearman_ci_high - m]))
            label = "all states" if name == "all" else "behind RBCs"
            ax.bar(x + (j - 0.5) * 0.38, m, 0.38, yerr=np.nan_to_num(err), capsize=3, color=colour, label=label)
        ax.axhline(CRITIC_TARGET, color="C3", ls="--", lw=0.8, label=f"target behind RBCs ({CRITIC_TARGET:g})")
        ax.axhline(0.0, color="0.3", lw=0.6)
        ax.set_xticks(
            x, [p.removeprefix("vessels_") for p in policies], fontsize=7, rotation=35, ha="right", rotation_mode="anchor"
        )
        world = "toy environment" if kind == "toy" else "R50 10 %, mean over maps"
        low = min(0.0, np.floor(np.nanmin(rows.spearman_ci_low) * 10) / 10)  # negative ranks stay visible
        ax.set(ylim=(low, 1), ylabel="Spearman(V, V_est)", title=f"{world} (95 % CI)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8)
    save_figure(fig, out / "fig5_candidates.png")
