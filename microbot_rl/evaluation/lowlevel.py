"""Batched evaluation of a low-level policy: many robots in lockstep, one policy call a step."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from joblib import Parallel, delayed
from stable_baselines3.common.policies import BasePolicy

from microbot_rl.control.baselines import PointRouteOracle
from microbot_rl.control.controller import Controller
from microbot_rl.control.learned import LearnedController
from microbot_rl.control.rollout import rollout
from microbot_rl.errors import CheckpointError, ConfigError, check_int, check_range
from microbot_rl.evaluation.metrics import first_arrival
from microbot_rl.evaluation.stats import summarise_over_maps
from microbot_rl.nav.policy import LoadedPolicy
from microbot_rl.world.maps import make_scene, placed_map
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.voxel_sensor import VoxelSensor


@dataclass(frozen=True)
class LowLevelResult:
    n_episodes: int
    success_fraction: float
    mean_steps: float  # control steps to first arrival, over successful episodes
    mean_optimal_steps: float  # straight-line distance / (v_sp t_c), over the same episodes
    # per successful episode: steps / its optimal steps; the mean ratio is dominated by the few
    # episodes a robot spends trapped behind RBCs, which these two separate from the rest
    median_steps_over_optimal: float
    slow_fraction: float  # successful episodes that took more than SLOW x their optimal steps


#: An episode slower than this many times its straight-line optimum counts as slow.
SLOW = 2.0


def sample_starts_targets(
    scene: Scene,
    n: int,
    distance: tuple[float, float],
    rng: np.random.Generator,
    margin: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Free starts and free targets at a Euclidean distance uniform in ``distance`` (a)."""
    starts, targets = [], []
    while len(starts) < n:
        s = scene.vessel.sample_inside(rng, 4 * n, margin)
        s = s[~scene.blocked(s)]
        d = rng.uniform(*distance, size=len(s))
        t = s + random_axes(rng, len(s)) * d[:, None]
        ok = ~scene.blocked(t) & ~scene.vessel.outside(t, margin, margin)
        starts.extend(s[ok])
        targets.extend(t[ok])
    return np.array(starts[:n]), np.array(targets[:n])


def lowlevel_episodes(
    scene: Scene, n_episodes: int, distance: tuple[float, float], seed: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The episodes :func:`evaluate_lowlevel` runs with ``seed``: starts, targets
    (:func:`sample_starts_targets`) and start orientations; the rollout's noise seed is
    ``seed`` too."""
    rng = np.random.default_rng(seed)
    starts, targets = sample_starts_targets(scene, n_episodes, distance, rng)
    return starts, targets, random_axes(rng, n_episodes)


def evaluate_lowlevel(
    policy: Controller | LoadedPolicy | BasePolicy,
    scene: Scene,
    sensor: VoxelSensor,
    physics: RobotParams,
    n_episodes: int = 200,
    distance: tuple[float, float] = (10.0, 40.0),
    max_steps: int = 200,
    arrival_threshold: float = 2.0,
    seed: int = 0,
) -> LowLevelResult:
    """Success fraction and steps to arrival against the straight-line optimum, for a trained
    policy (anything with SB3's ``predict``) or any
    :class:`~microbot_rl.control.controller.Controller`; a controller with a
    ``route_targets(scene, starts, goals)`` method (:class:`~microbot_rl.control.baselines.
    PointRouteOracle`) is fed the targets along its own routes."""
    starts, targets, orientations = lowlevel_episodes(scene, n_episodes, distance, seed)
    controller = policy if hasattr(policy, "act") else LearnedController(policy)
    route = getattr(controller, "route_targets", None)
    feed = route(scene, starts, targets) if route is not None else (lambda pos: targets)
    traj = rollout(
        controller,
        scene,
        starts,
        orientations,
        physics,
        sensor,
        feed,
        max_steps,
        seed=seed,
    )
    arrival = first_arrival(traj, targets, arrival_threshold)
    optimal = np.linalg.norm(targets - starts, axis=1) / physics.step_length
    return episode_statistics(arrival, optimal)


def episode_statistics(arrival: np.ndarray, optimal: np.ndarray) -> LowLevelResult:
    """The result of episodes with first-arrival steps ``arrival`` (``-1``: never) and
    straight-line optimal steps ``optimal``: means over the successful episodes, and per
    successful episode ``arrival / optimal``, its median and the share above :data:`SLOW`."""
    ok = arrival > 0
    if not ok.any():
        nan = float("nan")
        return LowLevelResult(len(arrival), 0.0, nan, nan, nan, nan)
    ratio = arrival[ok] / optimal[ok]
    return LowLevelResult(
        n_episodes=len(arrival),
        success_fraction=float(ok.mean()),
        mean_steps=float(arrival[ok].mean()),
        mean_optimal_steps=float(optimal[ok].mean()),
        median_steps_over_optimal=float(np.median(ratio)),
        slow_fraction=float(np.mean(ratio > SLOW)),
    )


class LowLevelEvaluator:
    """The learning curve's scoring function: :func:`evaluate_lowlevel` on named maps.

    :param worlds: named world specs (validation seeds, 2000-2999; never figure maps)
    :param sensor: the policy's sensor
    :param physics: physics of the evaluation (Brownian noise on)
    :param n_episodes: robots per map, stepped in lockstep
    :param distance: start-target Euclidean distance range (a)
    :param max_steps: control steps per episode
    :param arrival_threshold: inf-norm arrival distance (a)
    :param scene_dir: cache of placed maps
    :param seed: seed of starts, targets and noise (map ``i`` uses ``seed + i``)
    """

    def __init__(
        self,
        worlds: Mapping[str, WorldSpec],
        sensor: VoxelSensor,
        physics: RobotParams,
        n_episodes: int = 100,
        distance: Sequence[float] = (10.0, 40.0),
        max_steps: int = 200,
        arrival_threshold: float = 2.0,
        scene_dir: str | None = None,
        seed: int = 10_000,
    ) -> None:
        # A world set to null in a config (an experiment dropping a default map) is skipped.
        key = None if scene_dir is None else str(scene_dir)
        self.scenes = {n: placed_map(s, key) for n, s in worlds.items() if s is not None}
        self.sensor = sensor
        self.physics = physics
        self.n_episodes = check_int("callbacks.eval.evaluator.n_episodes", n_episodes, 1)
        lo = check_range("callbacks.eval.evaluator.distance[0]", distance[0], 0.0)
        hi = check_range("callbacks.eval.evaluator.distance[1]", distance[1], lo)
        self.distance = (lo, hi)
        self.max_steps = check_int("callbacks.eval.evaluator.max_steps", max_steps, 1)
        key = "callbacks.eval.evaluator.arrival_threshold"
        self.arrival_threshold = check_range(key, arrival_threshold, 0.0, low_inclusive=False)
        self.seed = check_int("callbacks.eval.evaluator.seed", seed, 0)

    def __call__(self, policy: Controller | LoadedPolicy | BasePolicy) -> dict[str, float]:
        out: dict[str, float] = {}
        for i, (name, scene) in enumerate(self.scenes.items()):
            r = evaluate_lowlevel(
                policy,
                scene,
                self.sensor,
                self.physics,
                self.n_episodes,
                self.distance,
                self.max_steps,
                self.arrival_threshold,
                seed=self.seed + i,
            )
            out[f"{name}/success"] = r.success_fraction
            out[f"{name}/mean_steps"] = r.mean_steps
            out[f"{name}/mean_optimal_steps"] = r.mean_optimal_steps
        return out


def per_map_rows(
    policy_name: str,
    policy: LoadedPolicy | PointRouteOracle,
    world_name: str,
    scenes: Iterable[Scene],
    distance: Sequence[float],
    n_episodes: int,
    max_steps: int,
    arrival_threshold: float,
    seed: int,
    noise: bool = True,
) -> list[dict]:
    """One row per map: :func:`evaluate_lowlevel` of ``policy`` (Brownian noise on unless
    ``noise`` is false: the authors' noise-free world, where a robot held behind an RBC stays
    held) on each of ``scenes`` (map ``k`` with seed ``seed + k``), with ``steps_over_optimal``."""
    physics = dataclasses.replace(policy.physics, noise=bool(noise))
    rows = []
    for k, scene in enumerate(scenes):
        r = evaluate_lowlevel(
            policy, scene, policy.sensor, physics, n_episodes, tuple(distance), max_steps, arrival_threshold, seed=seed + k
        )
        rows.append(
            {
                "policy": policy_name,
                "world": world_name,
                "map_seed": scene.seed,
                **dataclasses.asdict(r),
                "steps_over_optimal": r.mean_steps / r.mean_optimal_steps,
            }
        )
    return rows


def summarise_rows(rows: Sequence[dict], n_episodes: int) -> pd.DataFrame:
    """Per-map rows of :func:`per_map_rows` as a table: per policy and world the mean over maps
    of success and steps, with 95 % intervals across maps (:mod:`microbot_rl.evaluation.stats`;
    success's never narrower than the binomial interval of all episodes; NaN for a single map)."""
    table = summarise_over_maps(
        pd.DataFrame(rows).assign(n_episodes=n_episodes),
        ["policy", "world"],
        [
            "success_fraction",
            "mean_steps",
            "mean_optimal_steps",
            "steps_over_optimal",
            "median_steps_over_optimal",
            "slow_fraction",
        ],
        trials={"success_fraction": "n_episodes"},
    )
    table.insert(2, "n_episodes_per_map", n_episodes)
    return table


def lowlevel_table(
    policies: Mapping[str, LoadedPolicy | PointRouteOracle],
    cases: Sequence[Mapping],
    map_seeds: Sequence[int],
    n_episodes: int,
    max_steps: int,
    arrival_threshold: float,
    seed: int,
    scene_dir: str | None = None,
    n_jobs: int = 1,
) -> pd.DataFrame:
    """``make eval-lowlevel``'s table: each case (``policy``, ``world_name``, ``world`` spec,
    ``distance``, optionally ``noise: false``) on every map of ``map_seeds`` (noise on unless
    the case says otherwise; name such a case's world apart, e.g. ``R50_f10_noiseless``); per row the mean over maps of
    success and steps, with 95 % intervals across maps (:mod:`microbot_rl.evaluation.stats`).

    :param n_jobs: processes the (case, map) pairs are spread over (joblib); every pair is
        seeded on its own, so the table does not depend on it
    """
    n_jobs = check_int("n_jobs", n_jobs, 1)
    jobs = []
    for case in cases:
        world = case["world"]
        seeds = map_seeds if world.rbc_fraction > 0 else map_seeds[:1]  # free space: one map
        jobs += [(case, world.replace(seed=int(s)), k) for k, s in enumerate(seeds)]
    run = delayed(_case_on_map)
    rows = Parallel(n_jobs=n_jobs)(
        run(
            c["policy"],
            policies[c["policy"]],
            c["world_name"],
            w,
            k,
            c["distance"],
            n_episodes,
            max_steps,
            arrival_threshold,
            seed,
            scene_dir,
            bool(c.get("noise", True)),
        )
        for c, w, k in jobs
    )
    return summarise_rows([r for rs in rows for r in rs], n_episodes)


def committed_rows(committed: Path, kept: Mapping[str, str], cases: Sequence[Mapping]) -> pd.DataFrame:
    """The rows of the policies in ``kept`` (name -> why it cannot run now, e.g. its weights
    are not shipped) in the ``committed`` table, each kept policy reported on stdout. Called
    before anything runs.

    :raises CheckpointError: if the committed table lacks a row of a kept policy's cases (the
        reason names its directory and how to train it)
    """
    old = pd.read_csv(committed) if Path(committed).is_file() else pd.DataFrame(columns=["policy", "world"])
    have = set(zip(old.policy, old.world, strict=True))
    for name, why in kept.items():
        worlds = [c["world_name"] for c in cases if c["policy"] == name]
        lacking = [w for w in worlds if (name, w) not in have]
        if lacking:
            raise CheckpointError(f"{name} cannot run: {why}; {committed} has no row for it on {', '.join(lacking)}")
        print(f"{name}: committed rows kept ({', '.join(worlds)}) from {committed}: {why}")
    return old[old.policy.isin(list(kept))]


def in_case_order(tables: Sequence[pd.DataFrame], cases: Sequence[Mapping]) -> pd.DataFrame:
    """The rows of ``tables`` (one per case, keyed by ``policy`` and ``world``) in the order of
    ``cases``."""
    merged = pd.concat([t for t in tables if len(t)], ignore_index=True)
    keys = list(zip(merged.policy, merged.world, strict=True))
    return merged.iloc[[keys.index((c["policy"], c["world_name"])) for c in cases]].reset_index(drop=True)


def _case_on_map(
    policy_name, policy, world_name, world, k, distance, n_episodes, max_steps, arrival_threshold, seed, scene_dir, noise
) -> list[dict]:
    # map k of a case uses seed + k, as per_map_rows numbers its maps
    return per_map_rows(
        policy_name,
        policy,
        world_name,
        [make_scene(world, scene_dir)],
        distance,
        n_episodes,
        max_steps,
        arrival_threshold,
        seed + k,
        noise,
    )


#: The shipped policies' table (``make eval-lowlevel``), relative to the repository root; an
#: evaluation on your own map never writes it.
SHIPPED_TABLE = Path("results/lowlevel") / "metrics.csv"


def own_map_out(out: str | Path, root: str | Path) -> Path:
    """``out`` if it is not the shipped table (:data:`SHIPPED_TABLE` under ``root``).

    :raises ConfigError: naming ``out`` if it is
    """
    path = Path(out).resolve()
    if path == (Path(root) / SHIPPED_TABLE).resolve():
        allowed = f"a new file, not {SHIPPED_TABLE} (the shipped policies' table)"
        raise ConfigError("out", str(out), allowed)
    return path


def own_map_scenes(
    world: WorldSpec | None,
    map_file: str | Path | None,
    seeds: Sequence[int] | None = None,
    scene_dir: str | None = None,
) -> tuple[str, list[Scene]]:
    """The maps of an evaluation on your own world: a name for the table and the scenes.

    :param world: a world spec (``world=straight world.vessel.radius=25 ...``), placed on each
        of ``seeds`` (None: its own seed)
    :param map_file: or a saved map (``.npz`` from ``microbot-make-scene``), used as it is
    :raises ConfigError: unless exactly one of ``world`` and ``map_file`` is given
    :raises CheckpointError: for a missing or unreadable map file
    """
    if (world is None) == (map_file is None):
        allowed = "exactly one of world=<conf/world group> and map=<file.npz>"
        raise ConfigError("map", str(map_file), allowed)
    if map_file is not None:
        return Path(map_file).stem, [Scene.load(map_file)]
    if not isinstance(world, WorldSpec):
        raise ConfigError("world", world, "a world spec (conf/world/: straight, curved, free)")
    seeds = [world.seed] if seeds is None else [int(s) for s in seeds]
    if not seeds:
        raise ConfigError("world_seeds", [], "null (the world's seed) or at least one seed")
    name = f"{world.vessel.label()}_f{world.rbc_fraction:g}"
    return name, [make_scene(world.replace(seed=s), scene_dir) for s in seeds]


def own_map_table(
    policy: LoadedPolicy,
    policy_name: str,
    world: WorldSpec | None,
    map_file: str | Path | None,
    world_seeds: Sequence[int] | None,
    distance: Sequence[float],
    n_episodes: int,
    max_steps: int,
    arrival_threshold: float,
    seed: int,
    scene_dir: str | None = None,
) -> pd.DataFrame:
    """``policy`` on your own maps (:func:`own_map_scenes`), as :func:`lowlevel_table` scores
    the shipped ones: one row, the mean over the maps (95 % interval if more than one)."""
    name, scenes = own_map_scenes(world, map_file, world_seeds, scene_dir)
    rows = per_map_rows(policy_name, policy, name, scenes, distance, n_episodes, max_steps, arrival_threshold, seed)
    return summarise_rows(rows, n_episodes)
