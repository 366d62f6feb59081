"""Pieces every figure's computation shares: controllers by name, case files, failures."""

from __future__ import annotations

import itertools
import json
import traceback
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from microbot_rl.control.baselines import DirectSteering, OraclePlanner
from microbot_rl.control.learned import LearnedController
from microbot_rl.errors import ConfigError
from microbot_rl.io import atomic_write, atomic_write_csv
from microbot_rl.nav.policy import LoadedPolicy, load_policy
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene

CONTROLLERS = ("learned", "direct", "oracle")
#: The 26 lattice offsets {-30, 0, 30}^3 \ 0 (a) of Figs. 2C and 3A, B.
LATTICE = np.array([o for o in itertools.product((-30.0, 0.0, 30.0), repeat=3) if any(o)])


def make_controller(name: str, scene: Scene, physics: RobotParams, policy: LoadedPolicy | None):
    """``learned`` (the shipped policy), ``direct`` or ``oracle`` (the baselines)."""
    if name == "learned":
        if policy is None:
            raise ConfigError("controller", name, "a policy_dir for 'learned'")
        return LearnedController(policy)
    if name == "direct":
        return DirectSteering(physics)
    if name == "oracle":
        return OraclePlanner(scene, physics)
    raise ConfigError("controller", name, f"one of {CONTROLLERS}")


def policy_or_none(policy_dir: str | None) -> LoadedPolicy | None:
    return load_policy(policy_dir) if policy_dir else None


def trajectories_frame(traj: np.ndarray, physics: RobotParams, **columns) -> pd.DataFrame:
    """Long table ``robot, step, t, x, y, z, v_sp, w_max`` (+ constant columns) from
    ``(T + 1, N, 3)``; the physics columns let aggregation use the speeds the case ran with."""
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
    columns = {"v_sp": physics.v_sp, "w_max": physics.w_max, **columns}
    for k, v in columns.items():
        df[k] = v
    return df


def run_case(out_dir: Path, case: str, compute: Callable[[], dict[str, pd.DataFrame]]) -> bool:
    """Run one case; write its tables as ``cases/<case>.<table>.csv`` and ``<case>.done``.
    A failure writes ``<case>.failed`` with the traceback and returns False, so the other jobs
    of a sweep keep their results and the aggregation reports it."""
    cases = Path(out_dir) / "cases"
    cases.mkdir(parents=True, exist_ok=True)
    for stale in cases.glob(f"{case}.*"):
        stale.unlink()
    try:
        tables = compute()
    except Exception:
        atomic_write(cases / f"{case}.failed", lambda t: t.write_text(traceback.format_exc()))
        print(f"case {case} FAILED: see {cases / (case + '.failed')}")
        return False
    for name, df in tables.items():
        atomic_write_csv(df, cases / f"{case}.{name}.csv")
    atomic_write(cases / f"{case}.done", lambda t: t.write_text(json.dumps(sorted(tables))))
    return True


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


def write_metrics(out_dir: Path, metrics: pd.DataFrame, failed: list[str]) -> pd.DataFrame:
    """Write ``metrics.csv`` (rounded) and say which cases failed and are missing from it."""
    metrics = metrics.round(4)
    atomic_write_csv(metrics, Path(out_dir) / "metrics.csv")
    if failed:
        print(f"{Path(out_dir).name}: failed cases (not in the table): {', '.join(failed)}")
    return metrics
