"""Fig. 5: what the critic learned, against the shortest-path value estimate.

Cases (:class:`Fig5Case`):

- ``kind: toy``: the paper's toy environment, ``params.toy`` in ``conf/figure/fig5.yaml``: one
  target and a few RBCs placed by hand in free space, one in the way from the ``-x`` side, two
  stacked on the ``-y`` side, two off to the side. ``params.n_states`` free states ``(r, p)``
  are drawn uniformly in the ball of ``params.sample_radius`` around the target (at most the
  27.5 a the network's robot-frame target input reaches, ``nav.features.TARGET_CLIP``: beyond
  it the critic cannot tell distances apart), each with a uniformly random orientation ``p``,
  plus the five marked configurations ``params.toy.configurations`` (the paper's 1-5: close;
  behind one RBC; far and free; behind two RBCs; far and free again), each facing the target.
- ``kind: vessel``: the same analysis on placed figure maps (``map_seeds``, e.g. R50 at 10 %),
  the target a free point within 5 a of the vessel's centre: a correlation per map, the mean
  over maps with its t-interval, to check that the toy's answer is not a property of the
  hand-placed RBCs.

For every state, ``V(s) = Q(s, mu(s))`` and the critic's last hidden layer come from
:func:`~microbot_rl.evaluation.value.state_values` (observations built as the env builds them);
``l_s`` is the Dijkstra shortest free-path length on the robot-clearance planning grid, and
``V_est = gamma^(l_s / (v_sp t_c))`` (:mod:`microbot_rl.evaluation.value`). The states are
sampled, not reached: they have no past, so a policy with motion memory (``env.history > 0``)
reads what the env's robot reads on an episode's first step, nothing remembered
(:func:`~microbot_rl.evaluation.value.start_history`). A case may name its own ``policy``
(default: the figure's ``policy_dir``); ``fig5_candidates`` does.

**Orientation.** ``V`` depends on the heading, ``V_est`` does not (it counts the steps of a
robot already pointing along the path). Both are reported: ``sampled`` (each state's own random
heading, the paper's states ``(r, p)``, drawn in Panels A-C) and ``best_heading`` (per position
the largest ``V`` over ``params.n_orientations`` random headings, including the sampled one,
which estimates ``max_p V(r, p)``, the value of a robot pointing the best way: the closer match
to ``V_est``'s assumption; Panel C').

**Controls.** Most sampled states see the target, where ``l_s`` is the straight line, so the
correlation alone cannot tell a critic that knows the RBCs from one that measures the straight
line. Each row is therefore also given for the estimate without the RBCs (``no_rbc``: the same
grid with the vessel alone), and ``detour_cost.csv`` fits ``V`` against the free path length and
the detour the RBCs force (:func:`~microbot_rl.evaluation.value.detour_cost`): their slope
ratio is 1 if a detour costs the critic what the same free length does, 0 if it ignores them.

**Embedding.** Panels A and B embed the critic's last hidden layer (128 ReLU units, the
output before the final linear layer: ``V`` is a linear readout of it, so it is the
representation the value is computed from) with scikit-learn's ``TSNE`` (a maintained
implementation: Barnes-Hut, PCA initialisation, Euclidean distance on the raw activations),
fitted on the sampled states and the five configurations together (t-SNE has no transform for
new points).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf
from sklearn.manifold import TSNE

from microbot_rl.errors import ConfigError, check_int, check_range
from microbot_rl.evaluation.stats import mean_ci
from microbot_rl.evaluation.value import (
    PathLengthField,
    detour_cost,
    discount_factor,
    estimated_value,
    sample_free_states,
    state_values,
    value_correlations,
    value_of_steps,
)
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
from microbot_rl.io import atomic_write_csv
from microbot_rl.nav.features import TARGET_CLIP
from microbot_rl.nav.policy import LoadedPolicy, load_policy
from microbot_rl.world.maps import make_scene
from microbot_rl.world.rbc import padded_extent, random_axes
from microbot_rl.world.rbc_placement import OccupancyGrid
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec, check_map_seeds
from microbot_rl.world.vessel import FreeSpace, StraightVessel

KINDS = ("toy", "vessel")
ORIENTATIONS = ("sampled", "best_heading")


@dataclass
class Fig5Case:
    """One case of Fig. 5 (keys of ``cases.<name>`` in ``conf/figure/fig5.yaml``)."""

    kind: str  # toy | vessel
    radius: float = 50.0  # vessel radius (a), kind: vessel
    length: float = 100.0  # vessel length (a), kind: vessel
    rbc_fraction: float = 0.10  # kind: vessel
    map_seeds: list[int] = dataclasses.field(default_factory=list)  # kind: vessel
    policy: str | None = None  # policy directory; None: the figure's policy_dir


CASE = Fig5Case


def toy_scene(toy: DictConfig) -> Scene:
    """The toy environment: the RBCs of ``params.toy.rbcs`` in free space, none overlapping
    another (the placement's conservative occupancy grid checks it, as for placed maps)."""
    rbcs = list(toy.rbcs)
    for i, r in enumerate(rbcs):
        check_range(f"params.toy.rbcs[{i}].scale", r.scale, 0.5, 4.0)
        if len(r.centre) != 3 or len(r.axis) != 3 or not np.any(r.axis):
            raise ConfigError(
                f"params.toy.rbcs[{i}]",
                OmegaConf.to_container(r),
                "centre and axis of 3 numbers each, the axis not zero",
            )
    centres = np.array([r.centre for r in rbcs], dtype=np.float64).reshape(-1, 3)
    axes = np.array([r.axis for r in rbcs], dtype=np.float64).reshape(-1, 3)
    axes /= np.linalg.norm(axes, axis=1, keepdims=True).clip(1e-12)
    scales = np.array([r.scale for r in rbcs], dtype=np.float64)
    extent = float(np.abs(centres).max(initial=0.0)) + padded_extent(scales.max(initial=0.0), 0.0)[0] + 2.0
    occupancy = OccupancyGrid(FreeSpace(extent))
    for i in range(len(scales)):
        if not occupancy.fits(centres[i], axes[i], scales[i]):
            raise ConfigError(
                f"params.toy.rbcs[{i}]",
                OmegaConf.to_container(rbcs[i]),
                "an RBC that overlaps none of the RBCs listed before it",
            )
        occupancy.mark(centres[i], axes[i], scales[i])
    return Scene(FreeSpace(100.0), centres, axes, scales)


def _check_params(p: DictConfig) -> None:
    check_int("params.n_states", p.n_states, 10)
    check_range("params.sample_radius", p.sample_radius, 1.0, TARGET_CLIP)
    check_int("params.n_orientations", p.n_orientations, 1, 256)
    check_int("params.n_bootstrap", p.n_bootstrap, 100)
    check_range("params.detour_min", p.detour_min, 0.0)
    check_range("params.grid.resolution", p.grid.resolution, 0.1, 5.0)
    check_range("params.grid.margin", p.grid.margin, 0.0, 50.0)
    check_range("params.grid.hard_margin", p.grid.hard_margin, 0.0, 5.0)
    if p.tsne is not None:
        check_range("params.tsne.perplexity", p.tsne.perplexity, 2.0, 100.0)
        check_int("params.tsne.max_iter", p.tsne.max_iter, 250)


def _check_configurations(toy: DictConfig, scene: Scene, radius: float) -> np.ndarray:
    target = np.asarray(toy.target, dtype=np.float64)
    pos = np.array([c.position for c in toy.configurations], dtype=np.float64).reshape(-1, 3)
    for i, r in enumerate(pos):
        key = f"params.toy.configurations[{i}].position"
        if scene.blocked(r[None])[0]:
            raise ConfigError(key, r.tolist(), "a free robot position (not inside a padded RBC)")
        if not 0 < np.linalg.norm(r - target) <= radius:
            raise ConfigError(
                key,
                r.tolist(),
                f"within params.sample_radius = {radius} a of the target, not on it",
            )
    return pos


def compute_case(case: str, spec: Fig5Case, cfg: DictConfig) -> bool:
    p = cfg.params
    policy_dir = spec.policy or cfg.policy_dir

    def prepare():
        _check_params(p)
        if spec.kind not in KINDS:
            raise ConfigError(f"cases.{case}.kind", spec.kind, f"one of {list(KINDS)}")
        worlds = []
        if spec.kind == "vessel":
            check_map_seeds(f"cases.{case}.map_seeds", spec.map_seeds, str(p.get("seed_band", "figure")))
            vessel = StraightVessel(spec.radius, spec.length)
            worlds = [WorldSpec(vessel, spec.rbc_fraction, int(s)) for s in spec.map_seeds]
        else:
            _check_configurations(p.toy, toy_scene(p.toy), float(p.sample_radius))
        policy = load_policy(policy_dir)
        gamma = discount_factor(policy_dir)
        record = case_record(
            spec,
            policy.physics,
            policy.sensor,
            policy_dir,
            worlds=[w.to_dict() for w in worlds],
            gamma=gamma,
            seed=int(p.seed),
            params=OmegaConf.to_container(p, resolve=True),
        )
        if spec.kind == "toy":
            return record, lambda: _toy(policy, gamma, p)
        return record, lambda: _vessel(worlds, policy, gamma, p, cfg.paths.scene_dir)

    return run_case(Path(cfg.out_dir), case, prepare, reuse=cfg.reuse)


def _fields(scene: Scene, target: np.ndarray, p: DictConfig) -> tuple[PathLengthField, PathLengthField]:
    """``l_s`` around ``target`` in ``scene``, and the same grid's lengths without the RBCs
    (the vessel alone): their difference is the detour the RBCs force, free of the grid's
    direction-dependent lengthening, which both share."""
    args = (
        target,
        float(p.sample_radius + p.grid.margin),
        float(p.grid.resolution),
        float(p.grid.hard_margin),
    )
    return PathLengthField.build(scene, *args), PathLengthField.build(Scene(scene.vessel), *args)


def _sample(scene: Scene, field: PathLengthField, p: DictConfig, rng: np.random.Generator) -> np.ndarray:
    """``params.n_states`` free positions in the ball around the target, each with a free path
    to it (a pocket sealed off by RBCs has no ``l_s``)."""
    n = int(p.n_states)
    pos = np.empty((0, 3))
    for _ in range(20):
        cand = sample_free_states(scene, field.target, float(p.sample_radius), n, rng)
        pos = np.concatenate([pos, cand[np.isfinite(field(cand))]])
        if len(pos) >= n:
            return pos[:n]
    raise RuntimeError(f"fewer than {n} free states around {field.target.tolist()} reach it")


def _states(
    policy: LoadedPolicy,
    gamma: float,
    scene: Scene,
    fields: tuple[PathLengthField, PathLengthField],
    pos: np.ndarray,
    ori: np.ndarray,
    p: DictConfig,
    rng: np.random.Generator,
) -> tuple[pd.DataFrame, np.ndarray]:
    """A row per state (position, heading, distances, V, V_est, best-heading V, the estimate
    without RBCs) and the critic's last hidden layer at each state's own heading."""
    field, free_field = fields
    target = field.target
    value, hidden = state_values(policy, scene, pos, ori, target)
    k = int(p.n_orientations) - 1
    best = value
    if k > 0:
        other, _ = state_values(policy, scene, np.repeat(pos, k, axis=0), random_axes(rng, len(pos) * k), target)
        best = np.maximum(value, other.reshape(len(pos), k).max(axis=1))
    l_s, l_free = field(pos), free_field(pos)
    step = policy.physics.step_length
    table = pd.DataFrame(
        {
            "x": pos[:, 0],
            "y": pos[:, 1],
            "z": pos[:, 2],
            "px": ori[:, 0],
            "py": ori[:, 1],
            "pz": ori[:, 2],
            "euclidean": np.linalg.norm(pos - target, axis=1),
            "l_s": l_s,
            "l_free": l_free,
            "detour": l_s - l_free,
            "V": value,
            "V_best": best,
            "V_est": estimated_value(l_s, gamma, step),
            "V_est_no_rbc": estimated_value(l_free, gamma, step),
        }
    )
    return table, hidden


def _toy(policy: LoadedPolicy, gamma: float, p: DictConfig) -> dict[str, pd.DataFrame]:
    scene = toy_scene(p.toy)
    target = np.asarray(p.toy.target, dtype=np.float64)
    fields = _fields(scene, target, p)
    rng = np.random.default_rng(int(p.seed))
    pos = _sample(scene, fields[0], p, rng)
    sampled, hidden = _states(policy, gamma, scene, fields, pos, random_axes(rng, len(pos)), p, rng)
    conf_pos = _check_configurations(p.toy, scene, float(p.sample_radius))
    facing = target - conf_pos
    configs, conf_hidden = _states(
        policy,
        gamma,
        scene,
        fields,
        conf_pos,
        facing / np.linalg.norm(facing, axis=1, keepdims=True),
        p,
        rng,
    )
    configs.insert(0, "label", [str(c.label) for c in p.toy.configurations])
    configs.insert(0, "configuration", np.arange(1, len(configs) + 1))
    tables = {"states": sampled, "configurations": configs, "slice": _slice(fields[0])}
    if p.tsne is None:  # a table without the embedding (fig5_candidates)
        return tables
    tsne = TSNE(
        n_components=2,
        perplexity=float(p.tsne.perplexity),
        max_iter=int(p.tsne.max_iter),
        init="pca",
        random_state=int(p.seed),
        n_jobs=1,
    )
    emb = tsne.fit_transform(np.concatenate([hidden, conf_hidden]).astype(np.float64))
    sampled[["tsne_1", "tsne_2"]] = emb[: len(sampled)]
    configs[["tsne_1", "tsne_2"]] = emb[len(sampled) :]
    return tables


def _slice(field: PathLengthField) -> pd.DataFrame:
    """``l_s`` on the plane ``z = target z`` (every other voxel), for the environment panel."""
    g = field.grid
    iz = int(g.index(field.target)[2])
    step = max(1, int(round(1.0 / g.resolution)))
    ix = np.arange(0, g.blocked.shape[0], step)
    iy = np.arange(0, g.blocked.shape[1], step)
    xx, yy = np.meshgrid(ix, iy, indexing="ij")
    pts = g.point(np.stack([xx.ravel(), yy.ravel(), np.full(xx.size, iz)], axis=1))
    return pd.DataFrame(
        {
            "x": pts[:, 0],
            "y": pts[:, 1],
            "blocked": g.blocked[xx.ravel(), yy.ravel(), iz],
            "l_s": field.lengths[xx.ravel(), yy.ravel(), iz],
        }
    )


def _vessel(
    worlds: list[WorldSpec], policy: LoadedPolicy, gamma: float, p: DictConfig, scene_dir: str
) -> dict[str, pd.DataFrame]:
    frames = []
    for k, world in enumerate(worlds):
        scene = make_scene(world, scene_dir)
        rng = np.random.default_rng(int(p.seed) + k)
        centre = np.array([0.0, 0.0, 0.5 * world.vessel.length])
        target = sample_free_states(scene, centre, 5.0, 1, rng)[0]  # a free point near it
        fields = _fields(scene, target, p)
        pos = _sample(scene, fields[0], p, rng)
        table, _ = _states(policy, gamma, scene, fields, pos, random_axes(rng, len(pos)), p, rng)
        frames.append(table.assign(map_seed=world.seed))
    return {"states": pd.concat(frames, ignore_index=True)}


#: The value estimates compared with the learned V: Eq. 5 on the shortest free path, and the
#: same without the RBCs (only the vessel: the straight line in free space), the control that
#: says how much of the match the obstacles explain.
ESTIMATES = {"shortest_path": "V_est", "no_rbc": "V_est_no_rbc"}
CORRELATIONS = ("spearman", "pearson")
DETOUR = ("slope_free", "slope_detour", "detour_ratio")


def _summarise(g: pd.DataFrame, rec: dict, measure: Callable[..., dict], columns: list[str], names: tuple[str, ...]) -> dict:
    """``measure(*g[columns], n_resamples=, seed=)`` over a case: on one environment with its
    bootstrap intervals over states, or per map and then the mean over maps with the
    t-interval across maps (``names``: the measures to average; counts are summed)."""
    params = rec["params"]

    def call(m: pd.DataFrame, n_resamples: int, seed: int) -> dict:
        return measure(*(m[c] for c in columns), n_resamples=n_resamples, seed=seed)

    if rec["spec"]["kind"] != "vessel":
        row = call(g, int(params["n_bootstrap"]), int(params["seed"]))
        return {"n_maps": 1, **row, "interval": "bootstrap over states"}
    per_map = [call(m, 0, 0) for _, m in g.groupby("map_seed")]
    row: dict = {"n_maps": len(per_map), "interval": "t over maps"}
    for key in per_map[0]:
        if key.startswith("n_"):
            row[key] = int(sum(m[key] for m in per_map))
    for name in names:
        bounds = (-1.0, 1.0) if name in CORRELATIONS else None
        m, lo, hi = mean_ci([m[name] for m in per_map], bounds=bounds)
        row.update({name: m, f"{name}_ci_low": lo, f"{name}_ci_high": hi})
    return row


def _n_orientations(orientation: str, rec: dict) -> int:
    return 1 if orientation == "sampled" else int(rec["params"]["n_orientations"])


def correlation_rows(g: pd.DataFrame, rec: dict) -> list[dict]:
    """The correlations of the learned value with each estimate over the states ``g`` of one
    case (its record ``rec``): a row per orientation treatment and estimate (``orientation``,
    ``n_orientations``, ``estimate``, then :func:`value_correlations`' numbers)."""
    rows = []
    for orientation, value in zip(ORIENTATIONS, ("V", "V_best"), strict=True):
        key = {"orientation": orientation, "n_orientations": _n_orientations(orientation, rec)}
        for estimate, column in ESTIMATES.items():
            corr = _summarise(g, rec, value_correlations, [value, column], CORRELATIONS)
            rows.append({**key, "estimate": estimate, **corr})
    return rows


def _columns(names: tuple[str, ...]) -> list[str]:
    return [c for n in names for c in (n, f"{n}_ci_low", f"{n}_ci_high")]


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """Tables from the finished cases (their records and saved states only).

    ``metrics.csv``: a row per case, orientation treatment (``sampled``, ``best_heading``)
    and estimate (``shortest_path``: ``V_est``; ``no_rbc``: the same without the RBCs):
    ``n_states`` and the Spearman and Pearson correlations of the learned ``V`` with it.
    ``detour_cost.csv``: per case and orientation treatment, :func:`detour_cost`'s slopes of
    ``V`` per a of free path and per a of detour, and their ratio. ``configurations.csv``: the
    five marked states.
    """
    out = Path(cfg.out_dir)
    states, failed = finished_cases(out, "states")
    configs, _ = finished_cases(out, "configurations")
    slices, _ = finished_cases(out, "slice")
    records = case_records(out)
    rows, detours = [], []
    for case, g in states.groupby("case", sort=False) if len(states) else []:
        rec = records[case]
        case_key = {"case": case, "kind": rec["spec"]["kind"]}
        rows += [{**case_key, **row} for row in correlation_rows(g, rec)]
        for orientation, value in zip(ORIENTATIONS, ("V", "V_best"), strict=True):
            key = {**case_key, "orientation": orientation, "n_orientations": _n_orientations(orientation, rec)}
            cost = _summarise(g, rec, detour_cost, [value, "l_free", "detour"], DETOUR)
            detours.append({**key, **cost})
    head = ["case", "kind", "orientation", "n_orientations"]
    metrics = pd.DataFrame(rows)
    if len(metrics):
        metrics = metrics[[*head, "estimate", "n_maps", "n_states", *_columns(CORRELATIONS), "interval"]]
        detour = pd.DataFrame(detours)
        detour = detour[[*head, "n_maps", "n_states", "n_detour", *_columns(DETOUR), "interval"]]
        atomic_write_csv(detour.round(4), out / "detour_cost.csv")
    toy = [c for c, r in records.items() if r["spec"]["kind"] == "toy"]
    if toy:
        case = toy[0]
        rec = records[case]
        shown = states[states.case == case].drop(columns=["case", "map_seed"], errors="ignore")
        write_plot_data(out, "states", shown, 4)
        cf = configs[configs.case == case].drop(columns="case")
        write_plot_data(out, "configurations", cf, 4)
        atomic_write_csv(cf.drop(columns=["tsne_1", "tsne_2"]).round(4), out / "configurations.csv")
        write_plot_data(out, "slice", slices[slices.case == case].drop(columns="case"), 3)
        summary = metrics[(metrics.case == case) & (metrics.estimate == "shortest_path")]
        summary = summary.merge(detour[detour.case == case][["orientation", *_columns(DETOUR)]])
        target = rec["params"]["toy"]["target"]
        summary = summary.assign(
            gamma=float(rec["gamma"]), detour_min=float(rec["params"]["detour_min"]), target_x=target[0], target_y=target[1]
        )
        write_plot_data(out, "summary", summary, 4)
    return write_metrics(out, metrics, failed)


def plot(cfg: DictConfig) -> None:
    """Draw Fig. 5 from ``plot_data/`` only."""
    out = Path(cfg.out_dir)
    states = read_plot_data(out, "states")
    configs = read_plot_data(out, "configurations")
    field = read_plot_data(out, "slice")
    summary = read_plot_data(out, "summary").set_index("orientation")
    gamma = float(summary.gamma.iloc[0])
    fig = plt.figure(figsize=(16, 9.6), layout="constrained")
    grid = fig.add_gridspec(2, 3)
    target = summary[["target_x", "target_y"]].iloc[0].to_numpy()
    _environment(fig.add_subplot(grid[0, 0]), field, configs, target)
    for slot, (letter, column, title) in enumerate(
        [("A", "V", "learned V(s) = Q(s, μ(s))"), ("B", "V_est", "V_est = γ^(l_s / v_sp t_c)")]
    ):
        ax = fig.add_subplot(grid[0, 1 + slot])
        sc = ax.scatter(states.tsne_1, states.tsne_2, c=states[column], s=5, cmap="viridis", lw=0)
        fig.colorbar(sc, ax=ax, label=column)
        _mark(ax, configs.tsne_1, configs.tsne_2, configs.configuration)
        ax.set(
            title=f"{letter}  t-SNE of the critic's last hidden layer, colour: {title}",
            xlabel="t-SNE 1",
            ylabel="t-SNE 2",
        )
        ax.title.set_fontsize(9)
    for slot, (column, orientation, what) in enumerate(
        [
            ("V", "sampled", "each state's random heading"),
            ("V_best", "best_heading", "best of the sampled headings"),
        ]
    ):
        ax = fig.add_subplot(grid[1, slot])
        s = summary.loc[orientation]
        detour = states.detour > float(summary.detour_min.iloc[0])
        for mask, colour, label in (
            (~detour, "C0", "straight line free"),
            (detour, "C1", f"behind RBCs (detour > {s.detour_min:g} a)"),
        ):
            ax.scatter(
                states.V_est[mask],
                states[column][mask],
                s=4,
                alpha=0.5,
                lw=0,
                color=colour,
                label=f"{int(mask.sum())} states, {label}",
            )
        v = np.linspace(states.V_est.min(), 1.0, 50)
        ax.plot(
            v,
            value_of_steps(v, gamma),
            "k--",
            lw=0.8,
            label="(V_est − 1) / (1 − γ): the shortest path at v_sp",
        )
        _mark(ax, configs.V_est, configs[column], configs.configuration)
        low = min(states[column].min(), configs[column].min())
        high = max(states[column].max(), configs[column].max())
        ax.set_ylim(low - 0.05 * (high - low), high + 0.05 * (high - low))
        ax.set(
            xlabel="V_est (shortest-path estimate)",
            ylabel=f"{column} (learned; discounted return, reward −1 a step)",
            title=f"{'C' if slot == 0 else 'C′'}  {column} against V_est, {what}\n"
            f"Spearman {s.spearman:.3f} [{s.spearman_ci_low:.3f}, "
            f"{s.spearman_ci_high:.3f}], Pearson {s.pearson:.3f} "
            f"[{s.pearson_ci_low:.3f}, {s.pearson_ci_high:.3f}]",
        )
        ax.title.set_fontsize(9)
        ax.legend(fontsize=7, loc="lower right")
        ax.text(
            0.02,
            0.98,
            f"least squares, V per a: {s.slope_free:.2f} of free path l_free,\n"
            f"{s.slope_detour:.2f} of detour l_s − l_free: an a of detour\n"
            f"costs {s.detour_ratio:.2f} [{s.detour_ratio_ci_low:.2f}, "
            f"{s.detour_ratio_ci_high:.2f}] a of free path",
            transform=ax.transAxes,
            va="top",
            fontsize=7.5,
        )
    _table(fig.add_subplot(grid[1, 2]), configs)
    save_figure(fig, out / "fig5.png", also=("pdf",))


def _mark(ax, x, y, labels) -> None:
    """The paper's circled configuration numbers."""
    for xi, yi, n in zip(x, y, labels, strict=True):
        ax.annotate(
            str(n),
            (xi, yi),
            ha="center",
            va="center",
            fontsize=8,
            color="k",
            bbox={"boxstyle": "circle,pad=0.2", "fc": "white", "ec": "red", "lw": 1.2},
        )


def _environment(ax, field: pd.DataFrame, configs: pd.DataFrame, target: np.ndarray) -> None:
    """The toy environment's plane through the target: ``l_s``, the RBCs, the configurations."""
    xs, ys = np.sort(field.x.unique()), np.sort(field.y.unique())
    l_s = field.pivot_table(index="y", columns="x", values="l_s").reindex(index=ys, columns=xs)
    blocked = field.pivot_table(index="y", columns="x", values="blocked").reindex(index=ys, columns=xs)
    shown = np.where(np.isfinite(l_s.values) & (blocked.values < 0.5), l_s.values, np.nan)
    im = ax.pcolormesh(xs, ys, shown, cmap="magma_r", shading="nearest")
    ax.contour(xs, ys, shown, levels=np.arange(5, 60, 5), colors="w", linewidths=0.5)
    ax.contourf(xs, ys, blocked.values, levels=[0.5, 1.5], colors=["0.55"])
    plt.colorbar(im, ax=ax, label="l_s, shortest free path to the target (a)")
    ax.plot(*target, marker="*", color="cyan", ms=14, mec="k", ls="none", label="target")
    for c in configs.itertuples():
        ax.annotate(
            "",
            (c.x + 4 * c.px, c.y + 4 * c.py),
            (c.x, c.y),
            arrowprops={"arrowstyle": "->", "color": "red", "lw": 1.2},
        )
    _mark(ax, configs.x, configs.y, configs.configuration)
    ax.set(
        title="toy environment, plane z = 0 (grey: RBCs padded by the robot)",
        xlabel="x (a)",
        ylabel="y (a)",
        aspect="equal",
    )
    ax.title.set_fontsize(9)
    ax.legend(fontsize=7, loc="upper right")


def _table(ax, configs: pd.DataFrame) -> None:
    ax.axis("off")
    rows = [
        [
            str(c.configuration),
            c.label,
            f"{c.euclidean:.1f}",
            f"{c.l_s:.1f}",
            f"{c.V:.1f}",
            f"{c.V_best:.1f}",
            f"{c.V_est:.3f}",
        ]
        for c in configs.itertuples()
    ]
    table = ax.table(
        rows,
        colLabels=[
            "",
            "configuration",
            "|r − r_t| (a)",
            "l_s (a)",
            "V",
            "V, best\nheading",
            "V_est",
        ],
        loc="center",
        cellLoc="center",
        colWidths=[0.05, 0.3, 0.17, 0.1, 0.1, 0.12, 0.1],
    )
    table.auto_set_font_size(False)
    table.set_fontsize(8)
    table.scale(1.1, 1.8)
    ax.set_title("the five configurations (each facing the target)", fontsize=9)
