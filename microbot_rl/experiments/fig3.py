"""Fig. 3: navigation in vessels with RBCs, over several maps.

Cases, each a Hydra job (:class:`Fig3Case`):

- ``kind: lattice`` (Fig. 3A, B): the 26 targets ``start + {-30, 0, 30}^3 \\ 0`` (those inside
  the lumen) from the vessel centre or near the wall of an R = 50 vessel with a few RBCs, on
  the first map;
- ``kind: path`` (Fig. 3C-I): ``n_robots`` robots a map follow the straight axis path from
  ``z = 1`` to the top of a 500 a vessel (free space, R12/R25 at 10 %, R50 at 5/10 %);
- ``kind: curved`` (Fig. 3J-L): the same along the centreline of a curved vessel.

Path cases run on every map of ``map_seeds``. Metrics (:mod:`microbot_rl.evaluation.metrics`):
success (:func:`reached_end` within ``end_tolerance``), speed ratio (:func:`speed_ratio`, up to
arrival) and time to the end, first per map, then the mean over maps with a 95 % t-interval
across maps (:mod:`microbot_rl.evaluation.stats`); learned rows also give learned / oracle.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from microbot_rl.control.learned import LearnedController
from microbot_rl.control.paths import CenterlinePath, StraightPath
from microbot_rl.control.rollout import rollout
from microbot_rl.errors import ConfigError
from microbot_rl.evaluation.metrics import first_arrival, path_progress, reached_end, speed_ratio
from microbot_rl.evaluation.stats import summarise_over_maps
from microbot_rl.experiments.cases import (
    LATTICE,
    case_record,
    case_records,
    drivers,
    finished_cases,
    policy_for,
    read_plot_data,
    run_case,
    trajectories_frame,
    write_metrics,
    write_plot_data,
)
from microbot_rl.experiments.plot_style import CONTROLLER_STYLE, plt, save_figure
from microbot_rl.world.maps import make_scene
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import CurvedVessel, FreeSpace, StraightVessel, Vessel


@dataclass
class Fig3Case:
    """One case of Fig. 3 (keys of ``cases.<name>`` in ``conf/figure/fig3.yaml``)."""

    kind: str  # lattice | path | curved
    rbc_fraction: float
    length: float | None = None  # vessel length (a); None: params.length
    radius: float | None = None  # straight vessel radius (a); None: free space
    amplitude: float = 5.0  # curved vessel axis amplitude R1 (a)
    controller: str = "learned"
    start: list[float] = field(default_factory=lambda: [0.0, 0.0, 50.0])  # lattice start
    d_s: float | None = None  # Algorithm 1 look-ahead (a); None: params.d_s
    n_robots: int | None = None  # robots a map; None: params.n_robots
    map_seeds: list[int] | None = None  # None: params.map_seeds
    recovery: bool = False  # Algorithm 1 with the recovery rule (params.recovery)
    policy: str | None = None  # a policy directory for this case; None: policy_dir

    def vessel(self) -> Vessel:
        if self.kind == "curved":
            return CurvedVessel(amplitude=self.amplitude, length=self.length)
        if self.radius is None:
            return FreeSpace(extent=self.length)
        return StraightVessel(self.radius, self.length)

    def waypoints(self, vessel: Vessel) -> np.ndarray:
        if self.kind == "curved":
            return CenterlinePath(vessel, 1.0, self.length - 1.0).sample(0.25)
        return StraightPath([0.0, 0.0, 1.0], [0.0, 0.0, self.length - 1.0]).sample(0.25)


def _check(case: str, spec: Fig3Case, p: DictConfig) -> list[int]:
    if spec.kind not in ("lattice", "path", "curved"):
        raise ConfigError(f"cases.{case}.kind", spec.kind, "one of ['lattice', 'path', 'curved']")
    seeds = [int(s) for s in (spec.map_seeds or p.map_seeds)]
    if spec.kind == "lattice" or spec.rbc_fraction == 0:
        seeds = seeds[:1]  # one map: a lattice panel, or free space (no RBCs to vary)
    lo, hi = p.get("seed_range", (3000, 6999))
    bad = [s for s in seeds if not lo <= s <= hi]
    if bad:
        raise ConfigError(f"cases.{case}.map_seeds", bad, f"map seeds in [{lo}, {hi}]")
    return seeds


def free_point_near(scene: Scene, point: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """``point`` itself if free, else the nearest free point found around it."""
    for radius in np.arange(0.0, 15.0, 0.5):
        cand = point + rng.normal(size=(64, 3)) * radius * (radius > 0)
        free = cand[~scene.blocked(cand)]
        if len(free):
            return free[np.argmin(np.linalg.norm(free - point, axis=1))]
    raise RuntimeError(f"no free point within 15 a of {point.tolist()}")


def compute_case(case: str, spec: Fig3Case, cfg: DictConfig) -> bool:
    p = cfg.params
    spec = dataclasses.replace(spec, length=float(spec.length or p.length))

    def prepare():
        seeds = _check(case, spec, p)
        policy_dir = spec.policy or cfg.policy_dir
        policy = policy_for(spec.controller, policy_dir)
        sensor = policy.sensor if policy else instantiate(cfg.sensor)
        physics = dataclasses.replace(policy.physics if policy else instantiate(cfg.physics),
                                      noise=True)  # fmt: skip
        worlds = [WorldSpec(spec.vessel(), spec.rbc_fraction, s) for s in seeds]
        n = int(spec.n_robots or p.n_robots)
        d_s = float(spec.d_s or p.d_s)
        record = case_record(spec, physics, sensor, policy_dir,
                             worlds=[w.to_dict() for w in worlds], n_robots=n, d_s=d_s,
                             seed=int(p.seed), end_tolerance=float(p.end_tolerance))  # fmt: skip

        def compute() -> dict[str, pd.DataFrame]:
            frames, targets = [], []
            for k, world in enumerate(worlds):
                scene = make_scene(world, cfg.paths.scene_dir)
                rng = np.random.default_rng(int(p.seed) + k)
                if spec.kind == "lattice":
                    traj, tg = _lattice(scene, spec, physics, sensor, policy, rng, p)
                    targets.append(tg.assign(map_seed=world.seed))
                else:
                    traj = _path(scene, spec, physics, sensor, policy, rng, p, n, d_s)
                frames.append(trajectories_frame(traj, physics, map_seed=world.seed))
            out = {"traj": pd.concat(frames, ignore_index=True)}
            if targets:
                out["targets"] = pd.concat(targets, ignore_index=True)
            return out

        return record, compute

    return run_case(Path(cfg.out_dir), case, prepare)


def _lattice(scene, spec, physics, sensor, policy, rng, p):
    start = free_point_near(scene, np.asarray(spec.start, float), rng)
    targets = start + LATTICE
    targets = targets[~scene.blocked(targets) & ~scene.vessel.outside(targets, 2.0, 2.0)]
    n = len(targets)
    traj = rollout(LearnedController(policy), scene, np.repeat(start[None], n, 0),
                   np.tile([1.0, 0.0, 0.0], (n, 1)), physics, sensor, lambda pos: targets,
                   int(p.lattice_steps), seed=int(rng.integers(2**31)))  # fmt: skip
    arrival = first_arrival(traj, targets, 2.0)
    table = pd.DataFrame({"robot": np.arange(n), "tx": targets[:, 0], "ty": targets[:, 1],
                          "tz": targets[:, 2], "arrival_step": arrival,
                          "straight_line_steps": np.linalg.norm(targets - start, axis=1)
                          / physics.step_length})  # fmt: skip
    return traj, table


def _path(scene, spec, physics, sensor, policy, rng, p, n, d_s):
    waypoints = spec.waypoints(scene.vessel)
    oracle = OmegaConf.to_container(p.oracle, resolve=True)
    recovery = OmegaConf.to_container(p.recovery, resolve=True) if spec.recovery else None
    low, high = drivers(spec.controller, scene, physics, policy, waypoints, n, d_s, oracle,
                        recovery)  # fmt: skip
    start = free_point_near(scene, waypoints[0], rng)
    return rollout(low, scene, np.repeat(start[None], n, 0), random_axes(rng, n), physics, sensor,
                   high.targets, int(p.path_steps), seed=int(rng.integers(2**31)),
                   done=lambda pos: high.at_end(pos, float(p.end_tolerance)))  # fmt: skip


def per_map(traj: pd.DataFrame, record: dict) -> pd.DataFrame:
    """Success, speed ratio and time to the end of one path case, a row per map."""
    spec = Fig3Case(**record["spec"])
    physics = RobotParams(**record["physics"])
    samples = spec.waypoints(spec.vessel())
    rows = []
    for seed, g in traj.groupby("map_seed"):
        ok, speed, times = [], [], []
        for _, r in g.groupby("robot"):
            xyz = r[["x", "y", "z"]].to_numpy()
            hit, step = reached_end(xyz, samples[-1], record["end_tolerance"])
            ok.append(hit)
            speed.append(speed_ratio(xyz, samples, physics.t_c, physics.v_sp,
                                     stop=step if hit else None))  # fmt: skip
            if hit:
                times.append(step * physics.t_c)
        rows.append({"map_seed": seed, "success_fraction": float(np.mean(ok)),
                     "speed_ratio": float(np.mean(speed)),
                     "mean_time": float(np.mean(times)) if times else np.nan})  # fmt: skip
    return pd.DataFrame(rows)


def aggregate(cfg: DictConfig) -> pd.DataFrame:
    """Metrics from the finished cases' saved trajectories (no simulation), and the plot data."""
    out = Path(cfg.out_dir)
    traj, failed = finished_cases(out, "traj")
    targets, _ = finished_cases(out, "targets")
    records = case_records(out)
    rows = []
    for case, g in traj.groupby("case"):
        rec = records[case]
        spec = Fig3Case(**rec["spec"])
        world = {"case": case, "kind": spec.kind, "controller": spec.controller,
                 "recovery": spec.recovery, "policy": (rec["policy"] or {}).get("path"),
                 "main": not spec.recovery and spec.policy is None,
                 "R": spec.radius if spec.kind != "curved" else None,
                 "R1": spec.amplitude if spec.kind == "curved" else None,
                 "rbc_fraction": spec.rbc_fraction}  # fmt: skip
        if spec.kind == "lattice":
            tg = targets[targets.case == case]
            ok = tg.arrival_step > 0
            pm = pd.DataFrame([{"map_seed": tg.map_seed.iloc[0],
                                "success_fraction": float(ok.mean()),
                                "speed_ratio": float((tg.straight_line_steps[ok]
                                                      / tg.arrival_step[ok]).mean()),
                                "mean_time": float(tg.arrival_step[ok].mean()
                                                   * rec["physics"]["t_c"])}])  # fmt: skip
        else:
            pm = per_map(g, rec)
        table = summarise_over_maps(pm.assign(case=case), ["case"],
                                    ["success_fraction", "speed_ratio", "mean_time"])  # fmt: skip
        rows.append({**world, "n_robots": rec.get("n_robots", g.robot.nunique()),
                     "d_s": rec.get("d_s"), **table.iloc[0].drop("case").to_dict()})  # fmt: skip
    metrics = pd.DataFrame(rows)
    _vs_oracle(metrics)
    _plot_data(out, traj, records)
    return write_metrics(out, metrics, failed)


def _vs_oracle(metrics: pd.DataFrame) -> None:
    """Learned (and direct) over oracle, per world, for success and speed."""
    key = ["kind", "R", "R1", "rbc_fraction"]
    oracle = metrics[metrics.controller == "oracle"].set_index(key)
    if "recovery" not in metrics:
        metrics["recovery"] = False
    for col in ("success_fraction", "speed_ratio"):
        ref = metrics[key].apply(
            lambda r, col=col: oracle[col].get(tuple(r), np.nan) if len(oracle) else np.nan,
            axis=1,
        )
        metrics[f"{col}_vs_oracle"] = np.where(metrics.controller == "oracle", np.nan,
                                                metrics[col] / ref)  # fmt: skip


def _plot_data(out: Path, traj: pd.DataFrame, records: dict) -> None:
    """Decimated trajectories (first map, a few robots) and mean progress curves."""
    keep, progress = [], []
    for case, g in traj.groupby("case"):
        spec = Fig3Case(**records[case]["spec"])
        first = g[g.map_seed == g.map_seed.min()]
        if spec.controller == "learned" and not spec.recovery and spec.policy is None:
            robots = first.robot.unique()[: 26 if spec.kind == "lattice" else 6]
            sub = first[first.robot.isin(robots) & (first.step % 2 == 0)]
            keep.append(sub[["case", "robot", "t", "x", "y", "z"]])
        if spec.kind != "lattice" and not spec.recovery and spec.policy is None:
            samples = spec.waypoints(spec.vessel())
            L = path_progress(g[["x", "y", "z"]].to_numpy(), samples)
            # A map's rollout ends when all its robots are done: they stay at their end.
            wide = g.assign(L=L).pivot_table(index="t", columns=["map_seed", "robot"], values="L")
            wide = wide.ffill()
            per_map = wide.T.groupby(level="map_seed").mean().T  # the spread between maps
            every = (np.arange(len(wide)) % 5) == 0
            progress.append(pd.DataFrame({
                "case": case, "controller": spec.controller, "t": wide.index[every],
                "L": wide.mean(axis=1)[every].values,
                "L_map_min": per_map.min(axis=1)[every].values,
                "L_map_max": per_map.max(axis=1)[every].values,
            }))  # fmt: skip
    write_plot_data(out, "trajectories", pd.concat(keep, ignore_index=True), 2)
    write_plot_data(out, "progress", pd.concat(progress, ignore_index=True), 2)


V_SP = 100.0  # a/tau, only for the optimal-progress reference line


def _world(m) -> str:
    """A readable vessel name from a metrics row."""
    if m.kind == "curved":
        return f"curved R1={m.R1:g}, {100 * m.rbc_fraction:g} %"
    if m.rbc_fraction == 0 and (m.R is None or np.isnan(m.R)):
        return "free space"
    return f"R{m.R:g}, {100 * m.rbc_fraction:g} %"


def plot(cfg: DictConfig) -> None:
    """Draw Fig. 3 from ``plot_data/`` and ``metrics.csv`` only."""
    out = Path(cfg.out_dir)
    traj = read_plot_data(out, "trajectories")
    progress = read_plot_data(out, "progress")
    metrics = pd.read_csv(out / "metrics.csv")
    spec_of = {r.case: r for r in metrics.itertuples()}
    lattice = [c for c in traj.case.unique() if spec_of[c].kind == "lattice"]
    paths = [c for c in traj.case.unique() if spec_of[c].kind != "lattice"]
    ncol = max(len(paths), 4)
    fig = plt.figure(figsize=(2.9 * ncol, 8.2), layout="constrained")
    for i, c in enumerate(lattice[:2]):
        ax = fig.add_subplot(2, ncol, i + 1, projection="3d")
        for _, r in traj[traj.case == c].groupby("robot"):
            ax.plot(r.x, r.y, r.z, lw=0.5)
        ax.set(xlabel="x (a)", ylabel="y (a)", zlabel="z (a)")
        ax.set_title(f"{'AB'[i]}  lattice targets, {c.replace('lattice_', '')} start",
                     fontsize=8)  # fmt: skip
    ax_c = fig.add_subplot(2, ncol, (3, ncol))
    worlds = sorted({_world(spec_of[c]) for c in progress.case.unique()})
    for c, g in progress.groupby("case", sort=False):
        m = spec_of[c]
        colour = f"C{worlds.index(_world(m)) % 10}"
        ax_c.plot(g.t, g.L, ls=CONTROLLER_STYLE.get(m.controller, "-."), lw=1.1, color=colour,
                  label=f"{_world(m)}, {m.controller}")  # fmt: skip
        if m.controller == "learned" and "L_map_min" in g:
            ax_c.fill_between(g.t, g.L_map_min, g.L_map_max, color=colour, alpha=0.12, lw=0)
    tmax, lmax = progress.t.max(), progress.L.max()
    ax_c.plot([0, lmax / V_SP], [0, lmax], "k", lw=0.6, label="v_sp t (optimal)")
    ax_c.set_ylim(0, 1.08 * lmax)
    ax_c.set(xlabel="t (τ)", ylabel="mean distance along the path ⟨L⟩ (a)",
             title="C  progress along the path (mean over robots and maps; band: the spread of "
                   "the per-map means, learned)")  # fmt: skip
    ax_c.set_xlim(0, tmax)
    ax_c.legend(fontsize=6.5, ncol=4, loc="lower right", title="vessel, controller (colour, line)",
                title_fontsize=7)  # fmt: skip
    for i, c in enumerate(paths):
        ax = fig.add_subplot(2, ncol, ncol + i + 1)
        m = spec_of[c]
        lateral = "y" if m.kind == "curved" else "x"  # the curved axis bends in y
        for _, r in traj[traj.case == c].groupby("robot"):
            ax.plot(r[lateral], r.z, lw=0.4)
        if m.kind == "path" and not np.isnan(m.R):
            for s in (-1, 1):
                ax.axvline(s * m.R, color="0.3", lw=0.8)
        if m.kind == "curved":
            v = CurvedVessel(amplitude=m.R1, length=float(traj[traj.case == c].z.max()) + 1)
            z = np.linspace(0, v.length, 400)
            for s in (-1, 1):
                ax.plot(v.centreline(z)[:, 1] + s * v.radius_at(z), z, color="0.3", lw=0.8)
        ax.set(xlabel=f"{lateral} (a)", ylabel="z (a)",
               title=f"{'DEFGHIJKL'[i]}  {_world(m)}\nsuccess {m.success_fraction:.2f} "
                     f"({m.n_maps} maps)")  # fmt: skip
        ax.title.set_fontsize(8)
    save_figure(fig, out / "fig3.png", also=("pdf",))


CASE = Fig3Case
