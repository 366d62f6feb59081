"""What every figure's computation shares: typed cases, controllers by name, case records.

A figure config's ``cases`` are parsed into the figure's :class:`dataclasses.dataclass` schema
(an unknown or misspelt key is a :class:`~microbot_rl.errors.ConfigError` naming
``cases.<case>.<key>``). Each computed case writes under ``<out_dir>/cases/``:
``<case>.json`` (its resolved spec, worlds, physics, sensor, policy path and hash, seeds,
provenance), one CSV per table, and ``<case>.done`` (the tables and the hash of every file
the case wrote); a failure writes ``<case>.failed`` with the reason. A case whose record
equals what is asked (its resolved inputs, the policy's hash, the code version
:func:`~microbot_rl.provenance.source_hash` and the library versions) and whose files are
whole is reused, not recomputed (``reuse=false`` recomputes): a sweep killed or preempted
part-way reruns only the cases it had not finished. Aggregation reads the JSON records,
never the live config. What the plots need is written small under ``<out_dir>/plot_data/``
(committed), so ``stage=plot`` redraws every figure on a fresh clone.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import traceback
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import OmegaConf

from microbot_rl.control.baselines import DirectSteering, OracleRoute, algorithm1_trace
from microbot_rl.control.follower import PathFollower, Recovery
from microbot_rl.control.learned import LearnedController
from microbot_rl.errors import ConfigError
from microbot_rl.evaluation.stats import mean_ci
from microbot_rl.io import atomic_write, atomic_write_csv
from microbot_rl.nav.policy import LoadedPolicy, load_policy, weights_file
from microbot_rl.provenance import file_hash, library_versions, provenance, relative_to_repo, repo_relative_paths, source_hash
from microbot_rl.world.paths import PolylinePath
from microbot_rl.world.rbc_motion import STILL, RBCMotionParams
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec

CONTROLLERS = ("learned", "direct", "oracle")
#: The 26 lattice offsets {-30, 0, 30}^3 \ 0 (a) of Figs. 2C and 3A, B.
LATTICE = np.array([o for o in itertools.product((-30.0, 0.0, 30.0), repeat=3) if any(o)])


def parse_case(name: str, node: Mapping[str, Any], schema: type) -> Any:
    """The case ``name`` of a figure config as an instance of ``schema`` (a dataclass)."""
    fields = {f.name: f for f in dataclasses.fields(schema)}
    for key in node:
        if key not in fields:
            raise ConfigError(f"cases.{name}.{key}", node[key], f"a key of {sorted(fields)}")
    missing = dataclasses.MISSING
    required = [f for f, v in fields.items() if v.default is missing and v.default_factory is missing]
    for key in required:
        if key not in node:
            raise ConfigError(f"cases.{name}.{key}", None, "a value (required)")
    values = {
        k: (dict(v) if isinstance(v, Mapping) else list(v) if hasattr(v, "__iter__") and not isinstance(v, str) else v)
        for k, v in dict(node).items()
    }
    spec = schema(**values)
    if getattr(spec, "controller", "learned") not in CONTROLLERS:
        raise ConfigError(f"cases.{name}.controller", spec.controller, f"one of {CONTROLLERS}")
    return spec


def policy_for(controller: str, policy_dir: str | None) -> LoadedPolicy | None:
    """The shipped policy for ``learned`` cases (raises if it is missing), else None."""
    if controller != "learned":
        return None
    if not policy_dir:
        raise ConfigError("policy_dir", policy_dir, "a policy directory for 'learned' cases")
    return load_policy(policy_dir)


def recovery_rule(case_recovery: bool | Mapping[str, Any], params_recovery: Mapping[str, Any] | None) -> dict[str, Any] | None:
    """The :class:`Recovery` keywords of a case's ``recovery`` key: None for false,
    ``params.recovery`` for true, and ``params.recovery`` updated by the case's own keys
    where it gives a mapping (the validation study of the rule varies them per case)."""
    if not case_recovery:
        return None
    rule = dict(params_recovery or {})
    if isinstance(case_recovery, Mapping):
        rule.update(case_recovery)
    return rule


def drivers(
    controller: str,
    scene: Scene,
    physics: RobotParams,
    policy: LoadedPolicy | None,
    waypoints: np.ndarray,
    n: int,
    d_s: float,
    oracle: Mapping[str, Any],
    recovery: Mapping[str, Any] | None = None,
):
    """The low-level controller and the high-level target source of a path case.

    ``learned`` and ``direct`` follow the preset path with Algorithm 1 (look-ahead ``d_s``;
    with the :class:`Recovery` rule if ``recovery`` gives its parameters); ``oracle`` follows
    its route planned on the known scene (:class:`OracleRoute`, keyword arguments ``oracle``)
    with direct steering.
    """
    if controller == "oracle":
        if oracle.get("waypoint_spacing") is not None:  # follow the path as Algorithm 1 does
            waypoints = algorithm1_trace(waypoints, d_s, physics)
        return DirectSteering(physics), OracleRoute(scene, waypoints, n, **oracle)
    low = LearnedController(policy) if controller == "learned" else DirectSteering(physics)
    rule = Recovery(**recovery) if recovery is not None else None
    return low, PathFollower(PolylinePath(waypoints), d_s, n, recovery=rule, scene=scene)


def map_of(record: dict, seed: int) -> WorldSpec:
    """The world spec of a case's map with ``seed`` (from its record's ``worlds``)."""
    for w in record["worlds"]:
        if int(w["seed"]) == seed:
            return WorldSpec.from_dict(w)
    raise KeyError(f"no map with seed {seed} among the case's worlds")


def rbc_motion_for(spec: Any, cfg: Any) -> RBCMotionParams:
    """The RBC motion of a case: ``world.rbc_motion`` (still unless configured), switched on
    where the case sets ``rbc_motion: true``."""
    node = OmegaConf.select(cfg, "world.rbc_motion")
    motion = STILL if node is None else instantiate(node)
    if getattr(spec, "rbc_motion", False):
        motion = dataclasses.replace(motion, enabled=True)
    return motion


def moving_vs_still(specs: Mapping[str, Any], per_map: Mapping[str, pd.DataFrame], metrics: Sequence[str]) -> pd.DataFrame:
    """Each case with moving RBCs beside the case that differs from it only by still RBCs (so
    the same maps): ``still_case``, ``<metric>_still`` (its mean over the shared maps) and
    ``<metric>_change``, moving minus still, the mean of the per-map differences with their
    95 % t-interval (``_change_ci_low``, ``_change_ci_high``)."""
    rows = []
    for case, spec in specs.items():
        if not getattr(spec, "rbc_motion", False):
            continue
        twin = dataclasses.replace(spec, rbc_motion=False)
        still = next((c for c, s in specs.items() if s == twin), None)
        if still is None:
            continue
        moving, ref = per_map[case].set_index("map_seed"), per_map[still].set_index("map_seed")
        shared = moving.index.intersection(ref.index)
        row: dict[str, Any] = {"case": case, "still_case": still}
        for m in metrics:
            row[f"{m}_still"] = float(ref.loc[shared, m].mean())
            diff = (moving.loc[shared, m] - ref.loc[shared, m]).to_numpy()
            change = dict(zip(("", "_ci_low", "_ci_high"), mean_ci(diff), strict=True))
            row.update({f"{m}_change{k}": v for k, v in change.items()})
        rows.append(row)
    return pd.DataFrame(rows, columns=["case", "still_case"] if not rows else None)


def beside_main(metrics: pd.DataFrame, main_metrics: str | Path, key: Sequence[str], columns: Sequence[str]) -> pd.DataFrame:
    """A table of variants with, beside each row, the figure's own learned row of the same world
    (same ``key``, from the figure's ``main_metrics`` table): ``main_case`` and ``<column>_main``
    with its interval (``<column>_main_ci_low``, ``<column>_main_ci_high``)."""
    path = Path(main_metrics)
    if not path.is_file():
        print(f"{path} does not exist yet: the variants are shown without the figure's rows")
        return metrics
    main = pd.read_csv(path)
    own = (main.controller == "learned") & main["main"].astype(bool)
    if "rbc_motion" in main:
        own &= ~main["rbc_motion"].astype(bool)
    cols = [f"{c}{k}" for c in columns for k in ("", "_ci_low", "_ci_high")]
    main = main.loc[own, [*key, "case", *cols]]
    names = {"case": "main_case"} | {f"{c}{k}": f"{c}_main{k}" for c in columns for k in ("", "_ci_low", "_ci_high")}
    return metrics.merge(main.rename(columns=names), on=list(key), how="left")


def trajectories_frame(traj: np.ndarray, physics: RobotParams, **columns) -> pd.DataFrame:
    """Long table ``robot, step, t, x, y, z`` (+ constant columns) from ``(T + 1, N, 3)``."""
    steps, n = traj.shape[:2]
    df = pd.DataFrame(
        {
            "robot": np.tile(np.arange(n), steps),
            "step": np.repeat(np.arange(steps), n),
            "x": traj[:, :, 0].ravel(),
            "y": traj[:, :, 1].ravel(),
            "z": traj[:, :, 2].ravel(),
        }
    )
    df.insert(2, "t", df["step"] * physics.t_c)
    for k, v in columns.items():
        df[k] = v
    return df


def case_record(spec: Any, physics: RobotParams, sensor, policy_dir: str | None, **extra: Any) -> dict[str, Any]:
    """The resolved inputs of a case, as written to ``cases/<case>.json``."""
    policy = None
    if policy_dir and getattr(spec, "controller", "learned") == "learned":
        policy = {"path": relative_to_repo(policy_dir), "hash": file_hash(weights_file(policy_dir))}
    fields = dataclasses.asdict(spec)
    if fields.get("policy"):
        fields["policy"] = relative_to_repo(fields["policy"])
    return {
        "spec": fields,
        "physics": dataclasses.asdict(physics),
        "sensor": {"size": sensor.size, "voxel_width": sensor.voxel_width},
        "policy": policy,
        **extra,
        "provenance": provenance(),
    }


def run_case(out_dir: Path, case: str, prepare: Callable[[], tuple[dict, Callable[[], dict]]], reuse: bool = True) -> bool:
    """Run one case. ``prepare()`` validates the inputs and returns ``(record, compute)``; the
    case's previous results are replaced only once that succeeded. ``compute()`` returns the
    tables. Any failure writes ``<case>.failed`` with the reason and returns False, so the
    other jobs of a sweep keep their results and the runner reports it.

    :param reuse: keep a finished case whose record equals this one (inputs, code and library
        versions; not its provenance) and whose files all have their recorded hashes

    Paths inside the repository are recorded relative to its root (no machine path).
    """
    cases = Path(out_dir) / "cases"
    cases.mkdir(parents=True, exist_ok=True)
    try:
        record, compute = prepare()
    except Exception as e:
        return _failed(cases, case, e)
    record = repo_relative_paths({**record, "code_version": source_hash(), "library_versions": library_versions()})
    if reuse and _reusable(cases, case, record):
        print(f"case {case}: reused (same inputs, code and files as {cases / case}.json)")
        return True
    for stale in cases.glob(f"{case}.*"):
        stale.unlink()
    atomic_write(cases / f"{case}.json", lambda t: t.write_text(json.dumps(record, indent=1)))
    try:
        tables = compute()
    except Exception as e:
        return _failed(cases, case, e)
    for name, df in tables.items():
        atomic_write_csv(df, cases / f"{case}.{name}.csv")
    files = [f"{case}.json", *(f"{case}.{name}.csv" for name in sorted(tables))]
    done = {"tables": sorted(tables), "files": {f: file_hash(cases / f) for f in files}}
    atomic_write(cases / f"{case}.done", lambda t: t.write_text(json.dumps(done, indent=1)))
    return True


def _inputs(record: Mapping[str, Any]) -> Any:
    """A record without its provenance (which names the command and the date), as JSON reads it."""
    return json.loads(json.dumps({k: v for k, v in record.items() if k != "provenance"}))


def _reusable(cases: Path, case: str, record: Mapping[str, Any]) -> bool:
    """Whether case ``case`` finished with this record and its files are whole."""
    try:
        done = json.loads((cases / f"{case}.done").read_text())
        old = json.loads((cases / f"{case}.json").read_text())
    except (OSError, ValueError):
        return False
    if not isinstance(done, dict) or _inputs(old) != _inputs(record) or (cases / f"{case}.failed").exists():
        return False
    files = done.get("files") or {}
    return f"{case}.json" in files and all((cases / f).is_file() and file_hash(cases / f) == h for f, h in files.items())


def _failed(cases: Path, case: str, error: Exception) -> bool:
    atomic_write(
        cases / f"{case}.failed", lambda t: t.write_text(f"{type(error).__name__}: {error}\n\n" + traceback.format_exc())
    )
    print(f"case {case} FAILED: {type(error).__name__}: {error}")
    return False


def failure_reason(out_dir: Path, case: str) -> str:
    """The first line of ``cases/<case>.failed`` (the error and its message)."""
    return (Path(out_dir) / "cases" / f"{case}.failed").read_text().splitlines()[0]


def finished_cases(out_dir: Path, table: str) -> tuple[pd.DataFrame, list[str]]:
    """Concatenate ``table`` over finished cases; also the names of failed cases."""
    cases = Path(out_dir) / "cases"
    frames = [
        pd.read_csv(cases / f"{d.stem}.{table}.csv").assign(case=d.stem)
        for d in sorted(cases.glob("*.done"))
        if (cases / f"{d.stem}.{table}.csv").exists()
    ]
    failed = sorted(f.stem for f in cases.glob("*.failed"))
    return (pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()), failed


def configured(table: pd.DataFrame, cases: Sequence[str]) -> pd.DataFrame:
    """The rows of ``table`` whose case the figure config lists: a case left in ``cases/`` by
    another config (a row that moved to a variants figure, a renamed case) is dropped, so a
    table never mixes in results the config no longer asks for."""
    if "case" not in table:
        return table
    stale = sorted(set(table.case) - set(cases))
    if stale:
        print(f"not in the figure config, left out of the table: {', '.join(stale)}")
    return table[table.case.isin(list(cases))]


def case_records(out_dir: Path) -> dict[str, dict[str, Any]]:
    """The JSON record of every finished case, by case name."""
    cases = Path(out_dir) / "cases"
    return {d.stem: json.loads((cases / f"{d.stem}.json").read_text()) for d in sorted(cases.glob("*.done"))}


def write_metrics(out_dir: Path, metrics: pd.DataFrame, failed: list[str]) -> pd.DataFrame:
    """Write ``metrics.csv`` (rounded) and say which cases failed and are missing from it."""
    metrics = metrics.round(4)
    atomic_write_csv(metrics, Path(out_dir) / "metrics.csv")
    if failed:
        print(f"{Path(out_dir).name}: failed cases (not in the table): {', '.join(failed)}")
    return metrics


def write_plot_data(out_dir: Path, name: str, df: pd.DataFrame, decimals: int = 3) -> None:
    """A small table the plot stage reads (committed with the figure)."""
    atomic_write_csv(df.round(decimals), Path(out_dir) / "plot_data" / f"{name}.csv")


def read_plot_data(out_dir: Path, name: str) -> pd.DataFrame:
    path = Path(out_dir) / "plot_data" / f"{name}.csv"
    return pd.read_csv(path) if path.is_file() else pd.DataFrame()
