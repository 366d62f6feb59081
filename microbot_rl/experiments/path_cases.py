"""What every path-following figure shares: robots follow a preset path with Algorithm 1.

Fig. 3 (the axis path), Fig. 4 (the patrol), Fig. S6 (the axis path in a flow) and the
validation studies of the look-ahead and the recovery rule set a case up the same way; the
figure modules keep only what is their own (the path, the per-map metrics, the plot).

- :class:`PathCase`: the keys every path case has (controller, robots, look-ahead, maps,
  recovery rule, policy, moving RBCs); :class:`AxisPathCase` adds the vessel whose axis (or
  curved centreline) the robots follow from ``z = 1`` to the top.
- :func:`resolve`: a case's inputs from its keys and the figure config (map seeds checked
  against their :data:`~microbot_rl.world.spec.SEED_BANDS` band, policy, physics, worlds,
  RBC motion), as :class:`CaseInputs`, whose :meth:`~CaseInputs.record` is the case record:
  it describes the run as resolved, however a setting arrived (``world/rbc_motion=brownian``
  on the command line records ``rbc_motion: true`` as a case key does).
- :func:`follow_path`: one map's rollout along a path.
- :func:`identity_columns`, :func:`ratio_to_oracle`, :func:`finish_table`: a metrics row's
  identity, the learned / oracle ratios, the moving-RBC and variant columns of the table.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from microbot_rl.control.flow import FlowRemapped
from microbot_rl.control.rollout import rollout
from microbot_rl.errors import ConfigError
from microbot_rl.evaluation.metrics import reached_end, speed_ratio
from microbot_rl.experiments.cases import (
    beside_main,
    case_record,
    drivers,
    moving_vs_still,
    policy_for,
    rbc_motion_for,
    recovery_rule,
    run_case,
    trajectories_frame,
)
from microbot_rl.nav.policy import LoadedPolicy
from microbot_rl.world.flow import UNIFORM_FLOW, FlowParams
from microbot_rl.world.maps import placed_map
from microbot_rl.world.paths import CenterlinePath, StraightPath
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.rbc_motion import RBCMotionParams
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec, check_map_seeds
from microbot_rl.world.vessel import CurvedVessel, FreeSpace, StraightVessel, Vessel
from microbot_rl.world.voxel_sensor import VoxelSensor


@dataclass(kw_only=True)
class PathCase:
    """The keys every path case has (``cases.<name>`` of a figure config); ``None`` takes the
    figure's ``params`` value."""

    rbc_fraction: float
    controller: str = "learned"  # learned | direct | oracle
    n_robots: int | None = None  # robots a map; None: params.n_robots
    d_s: float | None = None  # Algorithm 1 look-ahead (a); None: params.d_s
    map_seeds: list[int] | None = None  # None: params.map_seeds
    recovery: bool | dict = False  # Algorithm 1 with the recovery rule (params.recovery; a
    # mapping updates it for this case)
    policy: str | None = None  # a policy directory for this case; None: policy_dir
    rbc_motion: bool = False  # RBCs in Brownian motion (world.rbc_motion, switched on)

    def one_map(self) -> bool:
        """Whether the case runs on the first map only: without RBCs every map is the same."""
        return self.rbc_fraction == 0

    def is_main(self) -> bool:
        """A row of the figure itself, not a variant (the recovery rule, another policy)."""
        return not self.recovery and self.policy is None

    def check(self, case: str) -> None:
        """Raise a :class:`ConfigError` naming ``cases.<case>.<key>`` for a bad key."""


@dataclass
class AxisPathCase(PathCase):
    """A path case along a vessel: ``kind: path`` follows the axis of a straight vessel (free
    space without ``radius``), ``kind: curved`` the centreline of a curved one, from ``z = 1``
    to ``z = length - 1`` (Fig. 3C-L, Fig. S6, the look-ahead and recovery studies)."""

    KINDS: ClassVar[tuple[str, ...]] = ("path", "curved")

    kind: str
    length: float | None = None  # vessel length (a); None: params.length
    radius: float | None = None  # straight vessel radius (a); None: free space
    amplitude: float = 5.0  # curved vessel axis amplitude R1 (a)
    flow: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # uniform, units of v_sp
    remap: bool = False  # the low-level controller behind FlowRemapped (Fig. S6)

    def check(self, case: str) -> None:
        if self.kind not in self.KINDS:
            raise ConfigError(f"cases.{case}.kind", self.kind, f"one of {list(self.KINDS)}")

    def vessel(self) -> Vessel:
        if self.kind == "curved":
            return CurvedVessel(amplitude=self.amplitude, length=self.length)
        if self.radius is None:
            return FreeSpace(extent=self.length)
        return StraightVessel(self.radius, self.length)

    def waypoints(self, vessel: Vessel) -> np.ndarray:
        """The path sampled every 0.25 a."""
        if self.kind == "curved":
            return CenterlinePath(vessel, 1.0, self.length - 1.0).sample(0.25)
        return StraightPath([0.0, 0.0, 1.0], [0.0, 0.0, self.length - 1.0]).sample(0.25)


@dataclass
class CaseInputs:
    """A path case resolved against its figure config: what its rollouts use.

    :param spec: the case's keys, ``rbc_motion`` as the run moves the RBCs
    :param seed: the case's base seed (``params.seed``; map ``k`` uses ``seed + k``)
    """

    spec: PathCase
    policy_dir: str | None
    policy: LoadedPolicy | None
    physics: RobotParams
    sensor: VoxelSensor
    worlds: list[WorldSpec]
    n_robots: int
    d_s: float
    rbc_motion: RBCMotionParams
    oracle: dict[str, Any]
    recovery: dict[str, Any] | None
    seed: int

    def record(self, **extra: Any) -> dict[str, Any]:
        """The case record (``cases/<case>.json``), everything as the run uses it: the spec,
        physics, sensor, policy, worlds, robots and look-ahead, the recovery rule (None: plain
        Algorithm 1) and the oracle's settings (None: not the oracle), ``extra``, and the RBC
        motion."""
        return case_record(
            self.spec,
            self.physics,
            self.sensor,
            self.policy_dir,
            worlds=[w.to_dict() for w in self.worlds],
            n_robots=self.n_robots,
            d_s=self.d_s,
            recovery_rule=self.recovery if self.spec.controller != "oracle" else None,
            oracle=self.oracle if self.spec.controller == "oracle" else None,
            **extra,
            rbc_motion=dataclasses.asdict(self.rbc_motion),
        )

    def maps(self, scene_dir: str | None) -> Iterator[tuple[WorldSpec, Scene, int]]:
        """Each world, its placed scene and its seed (``seed + k`` for the ``k``-th map)."""
        for k, world in enumerate(self.worlds):
            yield world, placed_map(world, scene_dir), self.seed + k


def case_map_seeds(spec: PathCase, params: Mapping[str, Any]) -> list[int]:
    """The map seeds a path case runs on (unchecked): its own or ``params.map_seeds``, the
    first only where :meth:`PathCase.one_map` (free space: no RBCs to vary)."""
    seeds = [int(s) for s in (spec.map_seeds or params["map_seeds"])]
    return seeds[:1] if spec.one_map() else seeds


def resolve(
    case: str,
    spec: PathCase,
    cfg: DictConfig,
    vessel: Vessel,
    flow: Sequence[float] | None = None,
) -> CaseInputs:
    """The inputs of path case ``case`` of a figure config ``cfg``, checked before any work
    (:meth:`PathCase.check`, the map seeds, the policy).

    Map seeds: the case's or ``params.map_seeds`` (the first only where :meth:`PathCase.one_map`),
    each in the band ``params.seed_band`` (default ``figure``). Physics: the policy's (or
    ``cfg.physics`` without one) with Brownian noise on and, if ``flow`` is given, that uniform
    flow in units of ``v_sp``.
    """
    p = cfg.params
    spec.check(case)
    seeds = check_map_seeds(f"cases.{case}.map_seeds", case_map_seeds(spec, p), str(p.get("seed_band", "figure")))
    policy_dir = spec.policy or cfg.policy_dir
    policy = policy_for(spec.controller, policy_dir)
    sensor = policy.sensor if policy else instantiate(cfg.sensor)
    base = policy.physics if policy else instantiate(cfg.physics)
    physics = dataclasses.replace(base, noise=True)
    if flow is not None:
        physics = dataclasses.replace(physics, flow=tuple(base.v_sp * np.asarray(flow)))
    motion = rbc_motion_for(spec, cfg)
    return CaseInputs(
        spec=dataclasses.replace(spec, rbc_motion=bool(motion.enabled)),
        policy_dir=policy_dir,
        policy=policy,
        physics=physics,
        sensor=sensor,
        worlds=[WorldSpec(vessel, spec.rbc_fraction, s) for s in seeds],
        n_robots=int(spec.n_robots or p.n_robots),
        d_s=float(spec.d_s or p.d_s),
        rbc_motion=motion,
        oracle=OmegaConf.to_container(p.oracle, resolve=True),
        recovery=recovery_rule(spec.recovery, OmegaConf.to_container(p.recovery, resolve=True)),
        seed=int(p.seed),
    )


def follow_path(
    inputs: CaseInputs,
    scene: Scene,
    waypoints: np.ndarray,
    start: np.ndarray,
    headings: np.ndarray,
    steps: int,
    tol: float,
    seed: int,
    remap: bool = False,
    flow: FlowParams = UNIFORM_FLOW,
) -> np.ndarray:
    """Positions ``(T + 1, N, 3)`` of the case's robots following ``waypoints`` from ``start``
    (a) with initial ``headings`` ``(N, 3)``, for at most ``steps`` control steps or until all
    are within ``tol`` (a) of the end (:func:`~microbot_rl.experiments.cases.drivers`: the
    learned or direct low level with Algorithm 1, or the oracle's route), in ``flow``
    (``world.flow``; default the uniform ``physics.flow``); ``remap`` puts the low level
    behind :class:`~microbot_rl.control.flow.FlowRemapped`, at the local flow where it varies."""
    n, physics = inputs.n_robots, inputs.physics
    low, high = drivers(
        inputs.spec.controller, scene, physics, inputs.policy, waypoints, n, inputs.d_s, inputs.oracle, inputs.recovery
    )
    if remap:
        low = FlowRemapped(low, physics, flow.field(scene.vessel, physics.flow, physics.v_sp))
    return rollout(
        low,
        scene,
        np.repeat(np.asarray(start, float)[None], n, 0),
        headings,
        physics,
        inputs.sensor,
        high.targets,
        steps,
        seed=seed,
        done=lambda pos: high.at_end(pos, tol),
        rbc_motion=inputs.rbc_motion,
        flow=flow,
    )


def free_point_near(scene: Scene, point: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """``point`` itself if free, else the nearest free point found around it."""
    for radius in np.arange(0.0, 15.0, 0.5):
        cand = point + rng.normal(size=(64, 3)) * radius * (radius > 0)
        free = cand[~scene.blocked(cand)]
        if len(free):
            return free[np.argmin(np.linalg.norm(free - point, axis=1))]
    raise RuntimeError(f"no free point within 15 a of {point.tolist()}")


def prepare_axis_case(case: str, spec: AxisPathCase, cfg: DictConfig) -> tuple[AxisPathCase, CaseInputs, dict]:
    """The case with its vessel length, its inputs and its record (``params.seed`` and
    ``params.end_tolerance`` recorded too)."""
    p = cfg.params
    spec = dataclasses.replace(spec, length=float(spec.length or p.length))
    inputs = resolve(case, spec, cfg, spec.vessel(), flow=spec.flow)
    return inputs.spec, inputs, inputs.record(seed=int(p.seed), end_tolerance=float(p.end_tolerance))


def compute_case(case: str, spec: AxisPathCase, cfg: DictConfig) -> bool:
    """``n_robots`` robots a map follow the case's vessel path from (near) its first point,
    for ``params.path_steps`` control steps or until all are within ``params.end_tolerance``."""
    p = cfg.params

    def prepare():
        axis, inputs, record = prepare_axis_case(case, spec, cfg)

        def compute() -> dict[str, pd.DataFrame]:
            frames = []
            for world, scene, seed in inputs.maps(cfg.paths.scene_dir):
                rng = np.random.default_rng(seed)
                waypoints = axis.waypoints(scene.vessel)
                start = free_point_near(scene, waypoints[0], rng)
                headings = random_axes(rng, inputs.n_robots)
                traj = follow_path(
                    inputs,
                    scene,
                    waypoints,
                    start,
                    headings,
                    int(p.path_steps),
                    float(p.end_tolerance),
                    seed=int(rng.integers(2**31)),
                    remap=axis.remap,
                )
                frames.append(trajectories_frame(traj, inputs.physics, map_seed=world.seed))
            return {"traj": pd.concat(frames, ignore_index=True)}

        return record, compute

    return run_case(Path(cfg.out_dir), case, prepare)


#: A path case's success fraction counts the robots of each map (:func:`~microbot_rl.evaluation.stats.success_ci`).
SUCCESS_TRIALS = {"success_fraction": "n_robots"}


def per_map(traj: pd.DataFrame, spec: AxisPathCase, record: Mapping[str, Any]) -> pd.DataFrame:
    """Success, speed ratio and time to the end of an axis path case, a row per map: success
    is :func:`~microbot_rl.evaluation.metrics.reached_end` within the recorded
    ``end_tolerance``, with the map's ``n_robots`` (what its success fraction counts); the
    speed ratio runs up to arrival; ``mean_time`` (tau) is over the robots that arrived: NaN on
    a map where none did, and such a map drops out of the mean over maps."""
    physics = RobotParams(**record["physics"])
    samples = spec.waypoints(spec.vessel())
    rows = []
    for seed, g in traj.groupby("map_seed"):
        ok, speed, times = [], [], []
        for _, r in g.groupby("robot"):
            xyz = r[["x", "y", "z"]].to_numpy()
            hit, step = reached_end(xyz, samples[-1], record["end_tolerance"])
            ok.append(hit)
            speed.append(speed_ratio(xyz, samples, physics.t_c, physics.v_sp, stop=step if hit else None))
            if hit:
                times.append(step * physics.t_c)
        rows.append(
            {
                "map_seed": seed,
                "n_robots": len(ok),
                "success_fraction": float(np.mean(ok)),
                "speed_ratio": float(np.mean(speed)),
                "mean_time": float(np.mean(times)) if times else np.nan,
            }
        )
    return pd.DataFrame(rows)


def identity_columns(spec: PathCase, record: Mapping[str, Any]) -> dict[str, Any]:
    """The columns that say what a metrics row ran: controller, recovery rule, policy path,
    whether it is a row of the figure itself (``main``), moving RBCs."""
    return {
        "controller": spec.controller,
        "recovery": bool(spec.recovery),
        "policy": (record["policy"] or {}).get("path"),
        "main": spec.is_main(),
        "rbc_motion": spec.rbc_motion,
    }


def ratio_to_oracle(metrics: pd.DataFrame, key: Sequence[str], columns: Sequence[str]) -> pd.DataFrame:
    """Add ``<column>_vs_oracle``: each row's value over the oracle's on the same world (same
    ``key``; NaN keys match), NaN for the oracle rows and where no oracle ran."""
    key = list(key)
    oracle = metrics.loc[metrics.controller == "oracle", [*key, *columns]].drop_duplicates(key)
    ref = metrics[key].merge(oracle, on=key, how="left")
    for col in columns:
        ratio = metrics[col].to_numpy() / ref[col].to_numpy()
        metrics[f"{col}_vs_oracle"] = np.where(metrics.controller == "oracle", np.nan, ratio)
    return metrics


def finish_table(
    metrics: pd.DataFrame,
    cfg: DictConfig,
    specs: Mapping[str, PathCase],
    maps: Mapping[str, pd.DataFrame],
    key: Sequence[str],
    columns: Sequence[str],
    oracle_columns: Sequence[str] | None = None,
) -> pd.DataFrame:
    """A path figure's metrics rows made a table: the ratios to the oracle (``oracle_columns``,
    default ``columns``), each moving-RBC row beside its still twin
    (:func:`~microbot_rl.experiments.cases.moving_vs_still`, per-map tables ``maps``), and in a
    table of variants (``main_metrics`` set) each row beside the figure's own of the same
    ``key`` (:func:`~microbot_rl.experiments.cases.beside_main`)."""
    metrics = ratio_to_oracle(metrics, key, columns if oracle_columns is None else oracle_columns)
    metrics = metrics.merge(moving_vs_still(specs, maps, columns), on="case", how="left")
    if cfg.get("main_metrics"):
        metrics = beside_main(metrics, cfg.main_metrics, key, columns)
    return metrics


CASE = AxisPathCase
