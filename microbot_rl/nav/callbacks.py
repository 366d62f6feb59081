"""SB3 callbacks: curriculum, batched evaluation (the learning curve) and checkpoints."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from pathlib import Path

import pandas as pd
from stable_baselines3.common.callbacks import BaseCallback

from microbot_rl.errors import check_int, check_range
from microbot_rl.io import atomic_write, atomic_write_csv
from microbot_rl.nav.evaluate import evaluate_lowlevel
from microbot_rl.robot import RobotParams
from microbot_rl.scene import Scene
from microbot_rl.voxel_sensor import VoxelSensor


def curriculum_fraction(episodes: float, t_s: float, t_e: float, t_d: float) -> float:
    """``D(k) / S_m = T_e + (T_s - T_e) exp(-k / T_d)`` after ``k`` episodes (SPEC sign)."""
    return t_e + (t_s - t_e) * math.exp(-episodes / t_d)


class CurriculumCallback(BaseCallback):
    """Grow the start-target distance cap with the number of finished episodes.

    :param t_s: starting fraction of ``S_m`` (authors: 0.3)
    :param t_e: final fraction (authors: 1)
    :param t_d: decay constant in episodes (authors: 10 000)
    """

    def __init__(self, t_s: float = 0.3, t_e: float = 1.0, t_d: float = 10_000.0, verbose=0):
        super().__init__(verbose)
        self.t_s = check_range("curriculum.t_s", t_s, 0.0, 1.0)
        self.t_e = check_range("curriculum.t_e", t_e, 0.0, 1.0)
        self.t_d = check_range("curriculum.t_d", t_d, 0.0, low_inclusive=False)
        self.episodes = 0

    @property
    def fraction(self) -> float:
        return curriculum_fraction(self.episodes, self.t_s, self.t_e, self.t_d)

    def _apply(self) -> None:
        self.training_env.env_method("set_curriculum", self.fraction)
        self.logger.record("curriculum/fraction", self.fraction)
        self.logger.record("curriculum/episodes", self.episodes)

    def _on_training_start(self) -> None:
        self._apply()

    def _on_step(self) -> bool:
        finished = int(self.locals["dones"].sum())
        if finished:
            self.episodes += finished
            self._apply()
        return True


class LowLevelEvalCallback(BaseCallback):
    """Every ``eval_freq`` steps, evaluate the policy (noise on, held-out maps) in lockstep and
    append a row to ``curve_path``: the learning curve.

    :param scenes: named evaluation maps (seeds never used in training)
    :param distance: start-target Euclidean distance range (a)
    """

    def __init__(
        self,
        scenes: dict[str, Scene],
        sensor: VoxelSensor,
        physics: RobotParams,
        curve_path: str | Path,
        eval_freq: int = 10_000,
        n_episodes: int = 100,
        distance: Sequence[float] = (10.0, 40.0),
        max_steps: int = 200,
        arrival_threshold: float = 2.0,
        curriculum: CurriculumCallback | None = None,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        self.scenes = scenes
        self.sensor = sensor
        self.physics = physics
        self.curve_path = Path(curve_path)
        self.eval_freq = check_int("callbacks.eval.eval_freq", eval_freq, 1)
        self.n_episodes = check_int("callbacks.eval.n_episodes", n_episodes, 1)
        self.distance = (float(distance[0]), float(distance[1]))
        self.max_steps = max_steps
        self.arrival_threshold = arrival_threshold
        self.curriculum = curriculum
        self.rows: list[dict] = []
        if self.curve_path.exists():  # resuming: keep the curve so far
            self.rows = pd.read_csv(self.curve_path).to_dict("records")
        self._t0 = time.time()
        self.wall_offset = 0.0
        self._last = 0

    def evaluate(self) -> dict:
        row: dict = {
            "timesteps": self.num_timesteps,
            "wall_s": round(self.wall_offset + time.time() - self._t0, 1),
        }
        if self.curriculum is not None:
            row["curriculum_fraction"] = self.curriculum.fraction
        for i, (name, scene) in enumerate(self.scenes.items()):
            r = evaluate_lowlevel(
                self.model.policy, scene, self.sensor, self.physics, self.n_episodes,
                self.distance, self.max_steps, self.arrival_threshold, seed=10_000 + i,
            )  # fmt: skip
            row[f"{name}/success"] = r.success_fraction
            row[f"{name}/mean_steps"] = r.mean_steps
            row[f"{name}/mean_optimal_steps"] = r.mean_optimal_steps
            self.logger.record(f"eval/{name}/success", r.success_fraction)
            self.logger.record(
                f"eval/{name}/steps_over_optimal", r.mean_steps / r.mean_optimal_steps
            )
        self.rows.append(row)
        atomic_write_csv(pd.DataFrame(self.rows), self.curve_path)
        return row

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last >= self.eval_freq:
            self._last = self.num_timesteps
            row = self.evaluate()
            if self.verbose:
                print(json.dumps(row))
        return True


def _to_file(path: Path, save) -> None:
    with open(path, "wb") as f:
        save(f)


class CheckpointCallback(BaseCallback):
    """Every ``save_freq`` steps write ``<dir>/model.zip``, ``replay_buffer.pkl`` and
    ``state.json`` (timesteps, curriculum episodes, noise calls), each atomically, so a crash or
    Ctrl-C never leaves a half-written checkpoint; ``train.py resume=<dir>`` continues from it."""

    def __init__(
        self,
        directory: str | Path,
        save_freq: int = 50_000,
        curriculum: CurriculumCallback | None = None,
        wall_offset: float = 0.0,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        self.wall_offset = wall_offset
        self._t0 = time.time()
        self.directory = Path(directory)
        self.save_freq = check_int("callbacks.checkpoint.save_freq", save_freq, 1)
        self.curriculum = curriculum
        self._last = 0

    def save(self) -> Path:
        d = self.directory
        d.mkdir(parents=True, exist_ok=True)
        atomic_write(d / "model.zip", lambda tmp: _to_file(tmp, self.model.save))
        atomic_write(
            d / "replay_buffer.pkl", lambda tmp: _to_file(tmp, self.model.save_replay_buffer)
        )
        noise = self.model.action_noise
        base = getattr(noise, "noises", [noise])[0] if noise is not None else None
        state = {
            "timesteps": int(self.model.num_timesteps),
            "curriculum_episodes": self.curriculum.episodes if self.curriculum else 0,
            "noise_calls": int(getattr(base, "calls", 0)),
            "wall_clock_s": round(self.wall_offset + time.time() - self._t0, 1),
        }
        atomic_write(d / "state.json", lambda tmp: tmp.write_text(json.dumps(state)))
        return d

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last >= self.save_freq:
            self._last = self.num_timesteps
            self.save()
        return True
