"""The network figure (beyond the paper): delivery to a target site in held-out vessel networks.

Each network is a seeded Murray-law tree (``params.tree``, :func:`~microbot_rl.world.network.
bifurcating_tree`) whose seed also places its RBCs (``params.map_seeds``, figure maps). A site on
the centreline of one of its leaf edges (drawn from the seed, at the arc fraction
``params.target_s``) is the target of two deliveries, both along the graph route
(:func:`~microbot_rl.control.network_routes.plan_network_route`):

- ``downstream``: from the root inlet (``params.start_offset`` a into the root edge) to the site,
  swimming with the flow;
- ``upstream``: from the site back to the same inlet point, against it.

The flow is the network's Hagen-Poiseuille flow (:class:`~microbot_rl.world.flow.NetworkFlow`)
with the mean speed ``params.mean_flows`` (units of ``v_sp``) in the root vessel. A case is a
controller at one hematocrit (``rbc_fraction``, placed as the case's ``placement`` says) over
every network, flow and direction, ``n_robots`` robots each with Brownian noise, the same seeds
for every controller: ``learned`` (Algorithm 1 along the route with a low-level policy, one of
``params.learned_policies``, behind :class:`~microbot_rl.control.flow.FlowRemapped` at the local
flow where ``remap``), ``direct`` and ``oracle`` (:mod:`microbot_rl.control.baselines`). A
learned case whose policy directory does not exist is skipped with a warning: its rows are
missing until the policy is shipped.

The reference is the time-optimal delivery (:func:`~microbot_rl.control.time_optimal.
time_optimal`): the fastest a robot of speed ``v_sp`` reaches the end tolerance ball about the
goal in the known flow and geometry (RBCs included), on a grid of ``params.reference_resolution``
with the stencil ``params.reference_reach`` (null: the 26 neighbours where the flow stays below
``sqrt(2) v_sp``, else 98 directions: the root's axis flows at twice the mean, 2 ``v_sp`` at
1 ``v_sp``, too fast for the robot to cross on the 26 neighbours) over the box of the route's
edges (in a tree every path between two points passes those edges); it is cached per map, flow
and delivery under ``params.reference_dir``.

Metrics, a row per case, flow and direction, each the mean over networks with its 95 % interval
(:func:`~microbot_rl.evaluation.stats.summarise_over_maps`): ``success_fraction`` (passing
within ``params.end_tolerance`` of the goal in ``params.max_steps`` control steps), ``time_over_optimum``
(arrival time over the reference, arrived robots on networks where the reference is finite)
and ``path_efficiency`` (route length over the distance the robot travelled to arrival, arrived
robots).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from microbot_rl.control.network_routes import TargetSite, plan_network_route
from microbot_rl.control.time_optimal import time_optimal
from microbot_rl.errors import ConfigError, check_int, check_range
from microbot_rl.evaluation.metrics import passed_within
from microbot_rl.evaluation.stats import summarise_over_maps
from microbot_rl.experiments.cases import (
    case_records,
    configured,
    finished_cases,
    policy_for,
    rbc_motion_for,
    recovery_rule,
    run_case,
    write_metrics,
    write_plot_data,
)
from microbot_rl.experiments.path_cases import CaseInputs, PathCase, follow_path, free_point_near
from microbot_rl.experiments.plot_style import colours, plt, save_figure
from microbot_rl.io import atomic_write
from microbot_rl.nav.policy import has_weights
from microbot_rl.world.flow import FlowParams, VelocityField
from microbot_rl.world.network import VesselNetwork, bifurcating_tree
from microbot_rl.world.paths import PolylinePath
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import PLACEMENTS, WorldSpec, check_map_seeds

log = logging.getLogger(__name__)

DIRECTIONS = ("downstream", "upstream")
#: A delivery's success fraction counts the robots of each network.
SUCCESS_TRIALS = {"success_fraction": "n_robots"}
METRICS = ("success_fraction", "time_over_optimum", "path_efficiency")
#: Robots of the first network whose trajectories a case keeps (every ``SAVED_STRIDE``-th step).
SAVED_ROBOTS, SAVED_STRIDE = 6, 2


@dataclass
class NetworkCase(PathCase):
    """One case of the network figure (``cases.<name>`` of ``conf/figure/fig_network.yaml``):
    the :class:`~microbot_rl.experiments.path_cases.PathCase` keys and

    :param learned: the learned controller's policy, a key of ``params.learned_policies``
    :param placement: how the RBCs are placed (``world.placement``: sequential or packed)
    :param remap: the low level behind :class:`~microbot_rl.control.flow.FlowRemapped`
    """

    learned: str = "zero_shot"
    placement: str = "sequential"
    remap: bool = False

    def one_map(self) -> bool:
        """Never: every seed is another network, with or without RBCs."""
        return False

    def check(self, case: str) -> None:
        if self.placement not in PLACEMENTS:
            raise ConfigError(f"cases.{case}.placement", self.placement, f"one of {list(PLACEMENTS)}")

    def policy_name(self) -> str | None:
        """The learned policy's key, None for a baseline."""
        return self.learned if self.controller == "learned" else None


CASE = NetworkCase


# --- networks, sites and routes -----------------------------------------------------------------


def network_of(params: Mapping[str, Any], seed: int) -> VesselNetwork:
    """The figure's network of ``seed``: :func:`bifurcating_tree` of ``params.tree``."""
    tree = dict(
        OmegaConf.to_container(params["tree"], resolve=True) if isinstance(params["tree"], DictConfig) else params["tree"]
    )
    return bifurcating_tree(**tree, seed=int(seed))


def world_of(params: Mapping[str, Any], spec: NetworkCase, seed: int) -> WorldSpec:
    """The map of network ``seed`` at the case's hematocrit, its RBCs placed by the same seed."""
    placement = spec.placement if spec.rbc_fraction > 0 else "sequential"
    return WorldSpec(network_of(params, seed), spec.rbc_fraction, seed, float(params["grid_fine"]), placement=placement)


def delivery_site(network: VesselNetwork, seed: int, s: float) -> TargetSite:
    """The target site of a network: a leaf edge drawn from ``seed``, at arc fraction ``s``."""
    leaves = np.flatnonzero(np.isin(network.edges[:, 1], network.outlets))
    return TargetSite(int(np.random.default_rng(seed).choice(leaves)), float(s))


def delivery_path(network: VesselNetwork, site: TargetSite, direction: str, offset: float) -> PolylinePath:
    """The graph route of a delivery: from ``offset`` a into the inlet's edge to the site
    (``downstream``) or back (``upstream``)."""
    route = plan_network_route(network, site).path
    trimmed = np.vstack([route.point(np.array([offset])), route.points[route.s > offset]])
    return PolylinePath(trimmed if direction == "downstream" else trimmed[::-1])


def route_box(network: VesselNetwork, site: TargetSite, margin: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """The box (a) that holds the lumen of every edge of the site's route."""
    route = plan_network_route(network, site)
    pts = np.vstack([network.centreline(e) for e in route.edges])
    pad = float(np.max(network.edge_radius[list(route.edges)])) + margin
    low, high = network.bounds()
    return np.maximum(pts.min(axis=0) - pad, low), np.minimum(pts.max(axis=0) + pad, high)


# --- the time-optimal reference -----------------------------------------------------------------


@dataclass(frozen=True)
class Delivery:
    """One delivery of a map: where the robots start and the free goal they must reach (a)."""

    direction: str
    waypoints: np.ndarray  # (P, 3) the route sampled every 0.25 a, start first, goal last
    start: np.ndarray
    goal: np.ndarray
    box: tuple[np.ndarray, np.ndarray]

    @property
    def route_length(self) -> float:
        return float(np.sum(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1)))


def deliveries(scene: Scene, params: Mapping[str, Any], seed: int) -> Iterator[Delivery]:
    """The downstream and upstream deliveries of the map ``scene`` of network ``seed``: start and
    goal moved to the nearest free point where an RBC covers them (the same for every case of
    that network and hematocrit)."""
    network = scene.vessel
    site = delivery_site(network, seed, float(params["target_s"]))
    box = route_box(network, site)
    for k, direction in enumerate(DIRECTIONS):
        rng = np.random.default_rng([seed, k])
        samples = delivery_path(network, site, direction, float(params["start_offset"])).sample(0.25)
        start = free_point_near(scene, samples[0], rng)
        goal = free_point_near(scene, samples[-1], rng)
        waypoints = np.vstack([start, samples[1:-1], goal])
        yield Delivery(direction, waypoints, start, goal, box)


def reference_time(
    scene: Scene,
    field: VelocityField,
    v_sp: float,
    delivery: Delivery,
    tolerance: float,
    resolution: float,
    reach: int | None = None,
) -> float:
    """The fastest time (tau) from the delivery's start to within ``tolerance`` (a) of its goal
    (:func:`time_optimal` over the route's box with the stencil ``reach``, which must resolve
    the cone of directions a flow faster than the robot leaves it; inf where no free voxel there
    is reachable)."""
    tt = time_optimal(scene, field, v_sp, delivery.start, delivery.goal, resolution, box=delivery.box, reach=reach)
    axes = [tt.low[d] + tt.resolution * np.arange(tt.field.shape[d]) for d in range(3)]
    near = [np.abs(a - delivery.goal[d]) < tolerance for d, a in enumerate(axes)]
    sub = tt.field[np.ix_(*near)]
    centres = np.stack(np.meshgrid(*[a[m] for a, m in zip(axes, near, strict=True)], indexing="ij"), axis=-1)
    inside = np.linalg.norm(centres - delivery.goal, axis=-1) < tolerance
    return float(min(sub[inside].min(initial=np.inf), tt.time))


def cached_reference(
    cache: Path | None, world: WorldSpec, flow: FlowParams, field: VelocityField, scene: Scene, v_sp: float, **what: Any
) -> float:
    """:func:`reference_time`, read from ``cache/<key>.json`` if computed before for the same map
    (its spec and its RBCs), flow, robot speed, delivery, tolerance and grid (the key hashes all
    of them)."""
    delivery: Delivery = what.pop("delivery")
    key_fields = {
        "world": world.digest,
        "rbcs": scene.rbc_digest(),
        "flow": dataclasses.asdict(flow),
        "v_sp": v_sp,
        "start": delivery.start.round(6).tolist(),
        "goal": delivery.goal.round(6).tolist(),
        "box": [b.round(6).tolist() for b in delivery.box],
        **what,
    }
    key = hashlib.sha256(json.dumps(key_fields, sort_keys=True).encode()).hexdigest()[:16]
    path = None if cache is None else Path(cache) / f"{world.name}_{key}.json"
    if path is not None and path.is_file():
        try:
            stored = json.loads(path.read_text())
            if stored["key"] == key_fields:
                return float(stored["time"])
        except (OSError, ValueError, KeyError):
            pass
    time = reference_time(scene, field, v_sp, delivery, what["tolerance"], what["resolution"], what["reach"])
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(path, lambda tmp: tmp.write_text(json.dumps({"key": key_fields, "time": time})))
    return time


# --- compute ------------------------------------------------------------------------------------


def check_params(p: DictConfig) -> None:
    """Raise a :class:`ConfigError` naming the key of the first figure setting out of range."""
    flows = [check_range(f"params.mean_flows[{i}]", v, 0.0) for i, v in enumerate(p.mean_flows)]
    if not flows:
        raise ConfigError("params.mean_flows", list(p.mean_flows), "one or more mean flows (units of v_sp)")
    check_range("params.target_s", p.target_s, 0.0, 1.0)
    check_range("params.start_offset", p.start_offset, 0.0)
    check_range("params.end_tolerance", p.end_tolerance, 0.0, low_inclusive=False)
    check_range("params.reference_resolution", p.reference_resolution, 0.1, 10.0)
    if p.reference_reach is not None:
        check_int("params.reference_reach", p.reference_reach, 1, 3)
    check_int("params.max_steps", p.max_steps, 1)


def policy_dir_of(case: str, spec: NetworkCase, cfg: DictConfig) -> str | None:
    """The policy directory of a learned case (``params.policy_root`` / its
    ``params.learned_policies`` name), None for a baseline."""
    if spec.controller != "learned":
        return None
    policies = cfg.params.learned_policies
    if spec.learned not in policies:
        raise ConfigError(f"cases.{case}.learned", spec.learned, f"a key of params.learned_policies: {list(policies)}")
    return str(Path(cfg.params.policy_root) / str(policies[spec.learned]))


def resolve_network_case(case: str, spec: NetworkCase, cfg: DictConfig) -> CaseInputs:
    """The inputs of a case, checked before any work: its networks (figure seeds), policy,
    physics (noise on, no uniform flow), robots and look-ahead."""
    p = cfg.params
    spec.check(case)
    check_params(p)
    seeds = check_map_seeds(f"cases.{case}.map_seeds", spec.map_seeds or p.map_seeds)
    policy_dir = policy_dir_of(case, spec, cfg)
    policy = policy_for(spec.controller, policy_dir)
    sensor = policy.sensor if policy else instantiate(cfg.sensor)
    base = policy.physics if policy else instantiate(cfg.physics)
    physics = dataclasses.replace(base, noise=True, flow=(0.0, 0.0, 0.0))
    motion = rbc_motion_for(spec, cfg)
    return CaseInputs(
        spec=dataclasses.replace(spec, rbc_motion=bool(motion.enabled)),
        policy_dir=policy_dir,
        policy=policy,
        physics=physics,
        sensor=sensor,
        worlds=[world_of(p, spec, s) for s in seeds],
        n_robots=int(spec.n_robots or p.n_robots),
        d_s=float(spec.d_s or p.d_s),
        rbc_motion=motion,
        oracle=OmegaConf.to_container(p.oracle, resolve=True),
        recovery=recovery_rule(spec.recovery, OmegaConf.to_container(p.recovery, resolve=True) if "recovery" in p else None),
        seed=int(p.seed),
    )


def missing_policy(case: str, spec: NetworkCase, cfg: DictConfig) -> str | None:
    """The policy directory of a learned case if it holds no policy yet, else None."""
    policy_dir = policy_dir_of(case, spec, cfg)
    if policy_dir is None or has_weights(policy_dir):
        return None
    return policy_dir


def compute_case(case: str, spec: NetworkCase, cfg: DictConfig) -> bool:
    """Every delivery of the case: each network, mean flow and direction, ``n_robots`` robots
    for ``params.max_steps`` control steps or until all arrived; a row per robot (with the
    reference time) and the first network's trajectories of a few robots."""
    p = cfg.params
    absent = missing_policy(case, spec, cfg)
    if absent is not None:
        log.warning("fig_network case %s skipped: no policy in %s (its rows stay missing)", case, absent)
        return True
    cache = Path(p.reference_dir) if p.get("reference_dir") else None

    def prepare():
        inputs = resolve_network_case(case, spec, cfg)
        record = inputs.record(params=OmegaConf.to_container(p, resolve=True))

        def compute() -> dict[str, pd.DataFrame]:
            rows, saved = [], []
            for k, (world, scene, seed) in enumerate(inputs.maps(cfg.paths.scene_dir)):
                for i, mean_flow in enumerate(p.mean_flows):
                    flow = FlowParams("poiseuille", float(mean_flow))
                    field = flow.field(scene.vessel, inputs.physics.flow, inputs.physics.v_sp)
                    for j, delivery in enumerate(deliveries(scene, p, world.seed)):
                        t_opt = cached_reference(
                            cache,
                            world,
                            flow,
                            field,
                            scene,
                            inputs.physics.v_sp,
                            delivery=delivery,
                            tolerance=float(p.end_tolerance),
                            resolution=float(p.reference_resolution),
                            reach=None if p.reference_reach is None else int(p.reference_reach),
                        )
                        rng = np.random.default_rng([seed, i, j])
                        traj = follow_path(
                            inputs,
                            scene,
                            delivery.waypoints,
                            delivery.start,
                            random_axes(rng, inputs.n_robots),
                            int(p.max_steps),
                            float(p.end_tolerance),
                            seed=int(rng.integers(2**31)),
                            remap=spec.remap and spec.controller == "learned",
                            flow=flow,
                        )
                        ident = {"map_seed": world.seed, "mean_flow": float(mean_flow), "direction": delivery.direction}
                        rows.append(robot_rows(traj, delivery, t_opt, inputs.physics.t_c, float(p.end_tolerance), ident))
                        if k == 0:
                            saved.append(saved_trajectories(traj, inputs.physics.t_c, ident))
            return {"robots": pd.concat(rows, ignore_index=True), "traj": pd.concat(saved, ignore_index=True)}

        return record, compute

    return run_case(Path(cfg.out_dir), case, prepare, reuse=cfg.reuse)


def robot_rows(
    traj: np.ndarray, delivery: Delivery, t_opt: float, t_c: float, tolerance: float, ident: Mapping[str, Any]
) -> pd.DataFrame:
    """A row per robot of one delivery: arrival (its move between two control steps came within
    ``tolerance`` a of the goal, :func:`passed_within`: a fast flow carries a robot through the
    ball in one step), its time (tau, at the end of that step), the distance travelled to it
    (a), the route length (a) and the reference time (tau)."""
    rows = []
    for robot in range(traj.shape[1]):
        xyz = traj[:, robot]
        hit, step = passed_within(xyz, delivery.goal, tolerance)
        stop = step if hit else len(xyz) - 1
        travelled = float(np.sum(np.linalg.norm(np.diff(xyz[: stop + 1], axis=0), axis=1)))
        rows.append(
            {
                **ident,
                "robot": robot,
                "arrived": hit,
                "time": step * t_c if hit else np.nan,
                "travelled": travelled,
                "route_length": delivery.route_length,
                "optimum_time": t_opt,
            }
        )
    return pd.DataFrame(rows)


def saved_trajectories(traj: np.ndarray, t_c: float, ident: Mapping[str, Any]) -> pd.DataFrame:
    """The first :data:`SAVED_ROBOTS` robots every :data:`SAVED_STRIDE`-th step (and the last)."""
    steps = np.unique(np.r_[np.arange(0, len(traj), SAVED_STRIDE), len(traj) - 1])
    part = traj[steps, :SAVED_ROBOTS]
    n = part.shape[1]
    return pd.DataFrame(
        {
            **ident,
            "robot": np.tile(np.arange(n), len(steps)),
            "step": np.repeat(steps, n),
            "t": np.repeat(steps * t_c, n),
            "x": part[:, :, 0].ravel(),
            "y": part[:, :, 1].ravel(),
            "z": part[:, :, 2].ravel(),
        }
    )


# --- aggregate ----------------------------------------------------------------------------------


def per_network(robots: pd.DataFrame) -> pd.DataFrame:
    """A row per case, network, flow and direction: robots, success fraction, time over the
    reference and path efficiency of the arrived robots (NaN where none arrived; time over the
    reference also NaN where the noise-free reference found no way, which a Brownian robot may
    still find: an arrival over an infinite reference is no ratio of 0)."""
    arrived = robots.arrived.astype(bool)
    referenced = arrived & np.isfinite(robots.optimum_time)
    robots = robots.assign(
        time_over_optimum=np.where(referenced, robots.time / robots.optimum_time, np.nan),
        path_efficiency=np.where(arrived, robots.route_length / robots.travelled, np.nan),
    )
    key = ["case", "map_seed", "mean_flow", "direction"]
    return (
        robots.groupby(key, sort=False)
        .agg(
            n_robots=("robot", "size"),
            success_fraction=("arrived", "mean"),
            time_over_optimum=("time_over_optimum", "mean"),
            path_efficiency=("path_efficiency", "mean"),
            optimum_time=("optimum_time", "first"),
        )
        .reset_index()
    )


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """``metrics.csv``, a row per case, mean flow and direction (means over networks with their
    95 % intervals), and the plot data (the example deliveries' trajectories), without simulating."""
    out = Path(cfg.out_dir)
    robots, failed = finished_cases(out, "robots")
    robots = configured(robots, cfg.cases)
    records = case_records(out)
    nets = per_network(robots)
    table = summarise_over_maps(
        nets, ["case", "mean_flow", "direction"], [*METRICS, "optimum_time"], trials=SUCCESS_TRIALS
    ).rename(columns={"n_maps": "n_networks"})
    ident = []
    for case in table.case.unique():
        spec = NetworkCase(**records[case]["spec"])
        ident.append(
            {
                "case": case,
                "controller": spec.controller,
                "policy": spec.policy_name(),
                "policy_path": (records[case]["policy"] or {}).get("path"),
                "remap": spec.remap and spec.controller == "learned",
                "rbc_fraction": spec.rbc_fraction,
                "placement": spec.placement if spec.rbc_fraction > 0 else "sequential",
                "n_robots": records[case]["n_robots"],
            }
        )
    metrics = pd.DataFrame(ident).merge(table, on="case") if ident else table
    if len(metrics):
        metrics = metrics.sort_values(["direction", "rbc_fraction", "controller", "policy", "mean_flow"], na_position="first")
        write_plot_data(out, "trajectories", example_trajectories(out, cfg, metrics), 2)
    return write_metrics(out, metrics, failed)


def example_trajectories(out: Path, cfg: DictConfig, metrics: pd.DataFrame) -> pd.DataFrame:
    """The saved robots of the example delivery (``params.example``: flow, direction) of every
    case on its first network: what the movie and the 3-D view replay."""
    traj, _ = finished_cases(out, "traj")
    if traj.empty:
        return traj
    ex = cfg.params.example
    keep = traj[
        traj.case.isin(metrics.case) & np.isclose(traj.mean_flow, float(ex.mean_flow)) & (traj.direction == str(ex.direction))
    ]
    return keep[["case", "map_seed", "mean_flow", "direction", "robot", "step", "t", "x", "y", "z"]]


# --- plot ---------------------------------------------------------------------------------------


def controller_label(row: Any) -> str:
    """A curve's legend entry: the controller, and the learned controller's policy."""
    if row.controller != "learned":
        return {"direct": "direct steering", "oracle": "oracle route"}.get(row.controller, row.controller)
    return f"learned ({row.policy})"


def phase_table(metrics: pd.DataFrame, direction: str, policy: str) -> pd.DataFrame:
    """The learned policy's success over mean flow (columns) and hematocrit (rows) in one
    direction, from the table."""
    rows = metrics[(metrics.controller == "learned") & (metrics.policy == policy) & (metrics.direction == direction)]
    return rows.pivot_table(index="rbc_fraction", columns="mean_flow", values="success_fraction", aggfunc="first")


def plot(cfg: DictConfig) -> None:
    """Draw the figure from ``metrics.csv`` only: success and time over the optimum against the
    mean flow (a row per direction and hematocrit, a hue per controller), and the phase diagram
    of the first learned policy's success over flow and hematocrit for each direction."""
    out = Path(cfg.out_dir)
    metrics = pd.read_csv(out / "metrics.csv")
    metrics["label"] = [controller_label(r) for r in metrics.itertuples()]
    fracs = sorted(metrics.rbc_fraction.unique())
    labels = sorted(metrics.label.unique(), key=lambda s: (not s.startswith("learned"), s))
    hue = colours(labels)
    policies = [k for k in cfg.params.learned_policies if (metrics.policy == k).any()]
    n_rows = len(DIRECTIONS) * len(fracs)
    flows = sorted(metrics.mean_flow.unique())
    dodge = 0.012 * (max(flows) - min(flows) or 1.0)
    fig = plt.figure(figsize=(15, 2.6 * n_rows + 1.0), layout="constrained")
    grid = fig.add_gridspec(n_rows, 3, width_ratios=[1, 1, 1.05])
    for d, direction in enumerate(DIRECTIONS):
        for f, frac in enumerate(fracs):
            r = d * len(fracs) + f
            ax_s, ax_t = fig.add_subplot(grid[r, 0]), fig.add_subplot(grid[r, 1])
            cell = metrics[(metrics.direction == direction) & (metrics.rbc_fraction == frac)]
            for c, label in enumerate(labels):
                m = cell[cell.label == label].sort_values("mean_flow")
                if m.empty:
                    continue
                x = m.mean_flow.to_numpy() + dodge * (c - (len(labels) - 1) / 2)  # apart where they agree
                for ax, col in ((ax_s, "success_fraction"), (ax_t, "time_over_optimum")):
                    y, low, high = (m[k].to_numpy(dtype=float) for k in (col, f"{col}_ci_low", f"{col}_ci_high"))
                    ax.errorbar(
                        x,
                        y,
                        yerr=[np.nan_to_num(y - low), np.nan_to_num(high - y)],
                        color=hue[label],
                        marker="o",
                        ms=3.5,
                        lw=1.1,
                        capsize=2,
                        label=label,
                    )
            where = f"{direction}, {100 * frac:.0f} % RBCs"
            ax_s.set(ylim=(-0.03, 1.05), ylabel="success fraction", title=f"{where}: success")
            ax_t.set(ylabel="time / time-optimal", title=f"{where}: arrival time over the optimum")
            ax_t.axhline(1.0, color="k", lw=0.5)
            ax_t.set_ylim(bottom=0.0)
            for ax in (ax_s, ax_t):
                ax.set_xticks(flows, [f"{v:g}" for v in flows])
                ax.title.set_fontsize(9)
                if r == n_rows - 1:
                    ax.set_xlabel("mean flow in the root vessel (v_sp)")
            if r == 0:
                ax_s.legend(fontsize=7.5, loc="lower left")
    if policies:
        half = n_rows // 2
        for d, direction in enumerate(DIRECTIONS):
            rows = slice(d * half, (d + 1) * half) if half else slice(d, d + 1)
            ax = fig.add_subplot(grid[rows, 2])
            draw_phase(ax, phase_table(metrics, direction, policies[0]), f"learned ({policies[0]}) success, {direction}")
    n_nets = int(metrics.n_networks.max())
    fig.suptitle(
        f"Delivery to a leaf site in held-out vessel networks ({n_nets} network{'s' * (n_nets != 1)} a cell, "
        f"{int(metrics.n_robots.max())} robots each): means over networks, 95 % intervals",
        fontsize=11,
    )
    save_figure(fig, out / f"{cfg.figure_name}.png", also=("pdf",))


def draw_phase(ax, table: pd.DataFrame, title: str) -> None:
    """A heat map of success over mean flow (x) and hematocrit (y), the value written in each cell."""
    values = table.to_numpy(dtype=float)
    image = ax.imshow(values, origin="lower", cmap="RdYlGn", vmin=0.0, vmax=1.0, aspect="auto")
    for (i, j), v in np.ndenumerate(values):
        if np.isfinite(v):
            ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=10, color="w" if v < 0.2 else "k")
    ax.set_xticks(range(len(table.columns)), [f"{v:g}" for v in table.columns])
    ax.set_yticks(range(len(table.index)), [f"{100 * v:.0f} %" for v in table.index])
    ax.set(xlabel="mean flow in the root vessel (v_sp)", ylabel="hematocrit (RBC volume fraction)")
    ax.set_title(title, fontsize=9)
    plt.colorbar(image, ax=ax, label="success fraction", shrink=0.8)
