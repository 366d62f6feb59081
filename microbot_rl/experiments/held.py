"""The critic where robots are held behind RBCs: its value against the return that followed.

The low-level table's slow tail is episodes in which a robot presses against an RBC for tens
of steps. This study asks whether the policy's own critic knows. Each case runs a policy on
the low-level table's episodes (:func:`~microbot_rl.evaluation.lowlevel.lowlevel_episodes`
with the same seeds as ``make eval-lowlevel``: map ``k`` with seed ``seed + k``, noise on) and
records, every ``stride`` control steps from the start until arrival, the state's learned value
``V = Q(s, mu(s))`` (:func:`~microbot_rl.evaluation.value.state_values`; a policy with motion
memory on the history it read in that state, the rollout's positions and actions replayed by
:func:`~microbot_rl.evaluation.value.trajectory_history`) and the discounted return the same
policy then collected, ``G = -(1 - gamma^k) / (1 - gamma)`` with ``k`` the
penalised steps before its first arrival within the training reward's threshold (``env.task.
arrival_threshold`` of the policy's config). A state is **held** if the robot came less than
``min_progress`` a closer to its target in the last ``window`` steps; every other state
(including all in the first ``window`` steps) is **moving**. A robot that never
arrives gives ``k`` = the steps left (censored): its ``G`` is an upper bound, so the
optimism ``V - G`` reported for it is a lower bound. Per map: the share of held states, and
for held and moving states the mean ``V``, ``G`` and ``V - G``; the table gives each as the
mean over maps with its 95 % t-interval.

The ablation runs' cases (``results/ablation/<name>/``) ship without weights: ``make held``
keeps their committed rows (``metrics.csv`` and the plot data of their first map), and says so
for each, naming the directory and the command that trains it; a case with neither weights
nor a committed row stops the aggregate stage. Train one (``microbot-train
experiment=ablation/<name> ship=true``) and its case is recomputed.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from string import ascii_uppercase

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf

from microbot_rl.control.learned import LearnedController
from microbot_rl.control.rollout import rollout
from microbot_rl.errors import CheckpointError, ConfigError, check_int, check_range
from microbot_rl.evaluation.lowlevel import lowlevel_episodes
from microbot_rl.evaluation.metrics import first_arrival
from microbot_rl.evaluation.stats import mean_ci
from microbot_rl.evaluation.value import discount_factor, state_values, trajectory_history
from microbot_rl.experiments.cases import (
    case_record,
    case_records,
    finished_cases,
    read_plot_data,
    run_case,
    write_metrics,
    write_plot_data,
)
from microbot_rl.experiments.plot_style import plt, save_figure
from microbot_rl.nav.policy import has_weights, load_policy, missing_weights
from microbot_rl.world.maps import placed_map
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import StraightVessel


@dataclass
class HeldCase:
    """One case (keys of ``cases.<name>`` in ``conf/figure/held.yaml``)."""

    policy: str  # policy directory
    radius: float  # a, straight vessel
    length: float = 100.0  # a
    rbc_fraction: float = 0.10
    map_seeds: list[int] = field(default_factory=lambda: [4001, 4002, 4003, 4004, 4005])


CASE = HeldCase


def reward_threshold(policy_dir: str | Path) -> float:
    """The inf-norm distance (a) within which the policy's training reward is 0."""
    path = Path(policy_dir) / "config.yaml"
    value = OmegaConf.select(OmegaConf.load(path), "env.task.arrival_threshold")
    if value is None:
        raise CheckpointError(f"{path} gives no env.task.arrival_threshold (the reward's)")
    return float(value)


def held_states(
    traj: np.ndarray, targets: np.ndarray, arrival: np.ndarray, window: int, min_progress: float, stride: int
) -> pd.DataFrame:
    """The sampled states of ``traj`` (``(T + 1, N, 3)``) before each robot's ``arrival``
    (first step within the reward's threshold, ``-1``: never): ``robot``, ``step``,
    ``penalised_steps`` (the -1 rewards still to come: ``arrival - step - 1``, the transition
    that arrives is rewarded 0; the steps left if censored), ``censored``, ``held`` and
    ``distance``."""
    n_steps = traj.shape[0] - 1
    dist = np.linalg.norm(traj - targets[None], axis=2)
    rows = []
    for t in range(0, n_steps, stride):
        before = (arrival < 0) | (t < arrival)
        robots = np.flatnonzero(before)
        # The step that arrives is rewarded 0: k - 1 penalties remain before it. A robot that
        # never arrives is penalised on every remaining step (censored).
        left = np.where(arrival[robots] > 0, arrival[robots] - t - 1, n_steps - t)
        rows.append(
            pd.DataFrame(
                {
                    "robot": robots,
                    "step": t,
                    "penalised_steps": left,
                    "censored": arrival[robots] < 0,
                    "held": (t >= window) & (dist[max(t - window, 0), robots] - dist[t, robots] < min_progress),
                    "distance": dist[t, robots],
                }
            )
        )
    return pd.concat(rows, ignore_index=True)


def discounted_return(steps: np.ndarray, gamma: float) -> np.ndarray:
    """``-(1 - gamma^k) / (1 - gamma)``: a reward of -1 for each of ``k`` steps."""
    return -(1.0 - gamma ** np.asarray(steps, dtype=np.float64)) / (1.0 - gamma)


def _check_params(p: DictConfig) -> None:
    check_int("params.n_episodes", p.n_episodes, 1)
    check_int("params.max_steps", p.max_steps, 1)
    check_int("params.window", p.window, 1, int(p.max_steps) - 1)
    check_int("params.stride", p.stride, 1)
    check_range("params.min_progress", p.min_progress, 0.0, low_inclusive=False)
    if len(p.distance) != 2 or not 0.0 < p.distance[0] <= p.distance[1]:
        raise ConfigError("params.distance", list(p.distance), "[low, high], 0 < low <= high")


def compute_case(case: str, spec: HeldCase, cfg: DictConfig) -> bool:
    p = cfg.params
    if not has_weights(spec.policy):
        print(f"held case {case}: {missing_weights(spec.policy)}; its committed row is kept")
        return True

    def prepare():
        _check_params(p)
        check_range(f"cases.{case}.rbc_fraction", spec.rbc_fraction, 0.0, 0.25)
        policy = load_policy(spec.policy)
        gamma, threshold = discount_factor(spec.policy), reward_threshold(spec.policy)
        physics = dataclasses.replace(policy.physics, noise=True)
        world = WorldSpec(StraightVessel(spec.radius, spec.length), spec.rbc_fraction)
        worlds = [world.replace(seed=int(s)) for s in spec.map_seeds]
        record = case_record(
            spec,
            physics,
            policy.sensor,
            spec.policy,
            seed=int(p.seed),
            worlds=[w.to_dict() for w in worlds],
            gamma=gamma,
            reward_threshold=threshold,
        )

        def compute() -> dict[str, pd.DataFrame]:
            tables = []
            for k, w in enumerate(worlds):
                scene = placed_map(w, cfg.paths.scene_dir)
                seed = int(p.seed) + k  # the low-level table's seed of map k
                starts, targets, start_ori = lowlevel_episodes(scene, int(p.n_episodes), tuple(p.distance), seed)
                oris, actions = [], []
                traj = rollout(
                    LearnedController(policy),
                    scene,
                    starts,
                    start_ori,
                    physics,
                    policy.sensor,
                    lambda pos, t=targets: t,
                    int(p.max_steps),
                    seed=seed,
                    record_orientations=oris,
                    record_actions=actions,
                )
                arrival = first_arrival(traj, targets, threshold)
                states = held_states(traj, targets, arrival, int(p.window), float(p.min_progress), int(p.stride))
                r, t = states.robot.to_numpy(), states.step.to_numpy()
                history = trajectory_history(policy, traj, actions, oris)
                read = None if history is None else history[t, r]  # what a policy with memory read there
                v, _ = state_values(policy, scene, traj[t, r], np.array(oris)[t, r], targets[r], read)
                tables.append(states.assign(map_seed=w.seed, V=v, G=discounted_return(states.penalised_steps, gamma)))
            return {"states": pd.concat(tables, ignore_index=True)}

        return record, compute

    return run_case(Path(cfg.out_dir), case, prepare, reuse=cfg.reuse)


def per_map(states: pd.DataFrame) -> pd.DataFrame:
    """Per map: ``held_fraction`` of the sampled states, and for held and moving states the
    mean ``V``, ``G``, ``V - G`` and their ``censored_fraction``."""
    rows = []
    for seed, g in states.groupby("map_seed"):
        row = {"map_seed": seed, "n_states": len(g), "held_fraction": g.held.mean()}
        for name, part in (("held", g[g.held]), ("moving", g[~g.held])):
            row[f"V_{name}"] = part.V.mean()
            row[f"G_{name}"] = part.G.mean()
            row[f"optimism_{name}"] = (part.V - part.G).mean()
            row[f"censored_{name}_fraction"] = part.censored.mean()
        rows.append(row)
    return pd.DataFrame(rows)


METRICS = (
    "held_fraction",
    "V_held",
    "G_held",
    "optimism_held",
    "censored_held_fraction",
    "V_moving",
    "G_moving",
    "optimism_moving",
    "censored_moving_fraction",
)


def committed_cases(cfg: DictConfig, done: set[str]) -> dict[str, tuple[dict, pd.DataFrame]]:
    """The committed ``metrics.csv`` row and first-map states of each case not run here whose
    policy has no weights, by case.

    :raises CheckpointError: naming the policy directory and how to train it, for such a case
        without a committed row
    """
    out = Path(cfg.out_dir)
    absent = [c for c in cfg.cases if c not in done and not has_weights(cfg.cases[c].policy)]
    if not absent:
        return {}
    metrics = pd.read_csv(out / "metrics.csv") if (out / "metrics.csv").is_file() else pd.DataFrame(columns=["case"])
    states = read_plot_data(out, "first_map_states")
    kept = {}
    for case in absent:
        why = missing_weights(cfg.cases[case].policy)
        row = metrics[metrics.case == case]
        if row.empty or states.empty or not (states.case == case).any():
            raise CheckpointError(f"held case {case}: {why}; {out} has no committed row for it")
        print(f"held case {case}: committed row kept ({why})")
        kept[case] = row.iloc[0].to_dict(), states[states.case == case]
    return kept


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """``metrics.csv``: a row per case, each metric's mean over maps and 95 % interval."""
    out = Path(cfg.out_dir)
    states, failed = finished_cases(out, "states")
    done = set(states.case) if len(states) else set()
    kept = committed_cases(cfg, done)
    records = case_records(out)
    rows, scatter = [], []
    for case in [c for c in cfg.cases if c in done or c in kept]:  # the config's order
        if case in kept:
            row, first = kept[case]
            rows.append(row)
            scatter.append(first)
            continue
        g = states[states.case == case]
        pm = per_map(g)
        spec = records[case]["spec"]
        row = {
            "case": case,
            "policy": Path(spec["policy"]).name,
            "radius": spec["radius"],
            "rbc_fraction": spec["rbc_fraction"],
            "n_maps": len(pm),
            "n_states": int(pm.n_states.sum()),
        }
        for m in METRICS:
            bounds = (0.0, 1.0) if m.endswith("_fraction") else None
            row[m], row[f"{m}_ci_low"], row[f"{m}_ci_high"] = mean_ci(pm[m], bounds=bounds)
        rows.append(row)
        first = g[g.map_seed == g.map_seed.iloc[0]]
        scatter.append(first[["case", "map_seed", "held", "censored", "V", "G"]])
    write_plot_data(out, "first_map_states", pd.concat(scatter, ignore_index=True), 2)
    return write_metrics(out, pd.DataFrame(rows), failed)


def plot(cfg: DictConfig) -> None:
    """One panel per case, V against G on its first map; the last, the optimism V - G over
    maps."""
    out = Path(cfg.out_dir)
    metrics = pd.read_csv(out / "metrics.csv")
    states = read_plot_data(out, "first_map_states")
    cases = list(metrics.case)
    ncols = min(len(cases), 3)
    nrows = -(-len(cases) // ncols)
    # The optimism bars get a full-width row of their own: one bar pair per case, labelled.
    fig = plt.figure(figsize=(4.6 * ncols, 4.2 * nrows + 3.6), layout="constrained")
    grid = fig.add_gridspec(nrows + 1, ncols, height_ratios=[4.2] * nrows + [3.6])
    axes = [fig.add_subplot(grid[k // ncols, k % ncols]) for k in range(len(cases))]
    axes.append(fig.add_subplot(grid[nrows, :]))
    for k, (ax, m) in enumerate(zip(axes, metrics.itertuples(), strict=False)):
        g = states[states.case == m.case]
        lo = min(g.V.min(), g.G.min()) - 2
        for held, colour, label in ((False, "0.6", "moving"), (True, "C3", "held")):
            s = g[g.held == held]
            ax.scatter(s.G, s.V, s=4, color=colour, alpha=0.5, label=f"{label} ({len(s)})")
        ax.plot([lo, 2], [lo, 2], "k--", lw=0.8, label="V = G")
        where = f"R{m.radius:g} {100 * m.rbc_fraction:g} %, map {int(g.map_seed.iloc[0])}"
        ax.set(
            xlabel="return that followed, G",
            ylabel="critic's value V = Q(s, μ(s))",
            title=f"{ascii_uppercase[k]}  {m.policy}, {where}",
        )
        ax.legend(fontsize=7, loc="lower right")
    ax = axes[len(cases)]
    x = np.arange(len(cases))
    for j, (name, colour) in enumerate((("moving", "0.6"), ("held", "C3"))):
        m = metrics[f"optimism_{name}"]
        err = np.abs(np.stack([m - metrics[f"optimism_{name}_ci_low"], metrics[f"optimism_{name}_ci_high"] - m]))
        ax.bar(x + (j - 0.5) * 0.38, m, 0.38, yerr=np.nan_to_num(err), capsize=3, color=colour, label=name)
    ax.axhline(0.0, color="k", lw=0.8)
    labels = [f"{m.policy.removeprefix('vessels_')}\nR{m.radius:g}" for m in metrics.itertuples()]
    ax.set_xticks(x, labels, fontsize=7)
    ax.set(
        ylabel="optimism V − G (return units ≈ steps)",
        title=f"{ascii_uppercase[len(cases)]}  optimism over maps (mean, 95 % CI)",
    )
    ax.legend(fontsize=7)
    save_figure(fig, out / "held.png")
