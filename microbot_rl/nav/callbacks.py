"""SB3 callbacks: curriculum, batched evaluation (the learning curve) and checkpoints."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Protocol

import pandas as pd
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import BasePolicy

from microbot_rl.errors import check_int, check_range
from microbot_rl.io import atomic_write_csv
from microbot_rl.nav.checkpoint import write_checkpoint


def curriculum_fraction(episodes: float, t_s: float, t_e: float, t_d: float) -> float:
    """``D(k) / S_m = T_e + (T_s - T_e) exp(-k / T_d)`` after ``k`` episodes (SPEC sign)."""
    return t_e + (t_s - t_e) * math.exp(-episodes / t_d)


class CurriculumCallback(BaseCallback):
    """Grow the start-target distance cap with the number of finished episodes and, with
    ``density_start`` set, the RBC fraction of the maps episodes are drawn from: a density
    curriculum, ``cap(k) = f_end + (f_start - f_end) exp(-k / density_t_d)``, applied through
    the env's ``set_density_cap`` (maps above the cap are not drawn). A cap applies from the
    next reset on (SB3 resets a finished episode before the callback sees it, so the episode
    after a change still draws under the previous cap).

    :param t_s: starting fraction of ``S_m`` (authors: 0.3)
    :param t_e: final fraction (authors: 1)
    :param t_d: decay constant in episodes (authors: 10 000)
    :param density_start: RBC fraction cap at the start; None: no density curriculum
    :param density_end: the cap it tends to and never reaches: above the densest map's
        fraction (the placement ceiling is ~0.14 in R50)
    :param density_t_d: its decay constant in episodes
    """

    def __init__(
        self,
        t_s: float = 0.3,
        t_e: float = 1.0,
        t_d: float = 10_000.0,
        density_start: float | None = None,
        density_end: float = 0.15,
        density_t_d: float = 400.0,
        verbose=0,
    ):
        super().__init__(verbose)
        self.t_s = check_range("curriculum.t_s", t_s, 0.0, 1.0)
        self.t_e = check_range("curriculum.t_e", t_e, 0.0, 1.0)
        self.t_d = check_range("curriculum.t_d", t_d, 0.0, low_inclusive=False)
        self.density_start = density_start
        if density_start is not None:
            check_range("curriculum.density_start", density_start, 0.0, 0.25)
        self.density_end = check_range("curriculum.density_end", density_end, 0.0, 0.25)
        self.density_t_d = check_range("curriculum.density_t_d", density_t_d, 0.0, low_inclusive=False)
        self.episodes = 0

    @property
    def fraction(self) -> float:
        return curriculum_fraction(self.episodes, self.t_s, self.t_e, self.t_d)

    @property
    def density_cap(self) -> float | None:
        if self.density_start is None:
            return None
        return curriculum_fraction(self.episodes, self.density_start, self.density_end, self.density_t_d)

    def _apply(self) -> None:
        self.training_env.env_method("set_curriculum", self.fraction)
        self.logger.record("curriculum/fraction", self.fraction)
        self.logger.record("curriculum/episodes", self.episodes)
        cap = self.density_cap
        if cap is not None:
            self.training_env.env_method("set_density_cap", cap)
            self.logger.record("curriculum/density_cap", cap)

    def _on_training_start(self) -> None:
        self._apply()

    def _on_step(self) -> bool:
        finished = int(self.locals["dones"].sum())
        if finished:
            self.episodes += finished
            self._apply()
        return True


class PolicyEvaluator(Protocol):
    """Scores a policy: named metrics such as ``R50_f10/success``. Training builds one from
    ``callbacks.eval.evaluator`` (e.g. :class:`microbot_rl.evaluation.lowlevel.LowLevelEvaluator`),
    so the learner never imports the evaluation code it is judged by."""

    def __call__(self, policy: BasePolicy) -> dict[str, float]: ...


class LowLevelEvalCallback(BaseCallback):
    """Every ``eval_freq`` steps, score the policy with ``evaluator`` and append a row to
    ``curve_path``: the learning curve (``timesteps``, ``wall_s``, ``curriculum_fraction`` and
    the evaluator's metrics).

    :param evaluator: the scoring function (validation maps only, noise on)
    :param curve_path: the CSV the rows go to (kept and continued when resuming)
    :param eval_freq: environment steps between evaluations
    :param curriculum: logged beside the metrics, if given
    """

    def __init__(
        self,
        evaluator: PolicyEvaluator,
        curve_path: str | Path,
        eval_freq: int = 10_000,
        curriculum: CurriculumCallback | None = None,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        self.evaluator = evaluator
        self.curve_path = Path(curve_path)
        self.eval_freq = check_int("callbacks.eval.eval_freq", eval_freq, 1)
        self.curriculum = curriculum
        self.rows: list[dict] = []
        if self.curve_path.exists():  # resuming: keep the curve so far
            self.rows = pd.read_csv(self.curve_path).to_dict("records")
        self._t0 = time.time()
        self.wall_offset = 0.0
        self._last = 0

    def start_at(self, timesteps: int) -> None:
        """Count the steps to the next evaluation from ``timesteps`` (a resumed run's step
        count: it does not re-evaluate at once)."""
        self._last = int(timesteps)

    def evaluate(self) -> dict:
        row: dict = {
            "timesteps": self.num_timesteps,
            "wall_s": round(self.wall_offset + time.time() - self._t0, 1),
        }
        if self.curriculum is not None:
            row["curriculum_fraction"] = self.curriculum.fraction
        metrics = self.evaluator(self.model.policy)
        row.update(metrics)
        for k, v in metrics.items():
            self.logger.record(f"eval/{k}", v)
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


class WallClockLimit(BaseCallback):
    """Stop learning once the run (with the wall clock of the run it resumes) has trained for
    ``max_seconds``: algorithms are compared at equal wall clock, not at equal steps."""

    def __init__(self, max_seconds: float, wall_offset: float = 0.0, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.max_seconds = check_range("max_wall_clock_s", max_seconds, 0.0, low_inclusive=False)
        self.wall_offset = wall_offset
        self._t0 = time.time()

    def _on_step(self) -> bool:
        return self.wall_offset + time.time() - self._t0 < self.max_seconds


class ResumableCheckpoint(BaseCallback):
    """Every ``save_freq`` steps write a checkpoint (:func:`~microbot_rl.nav.checkpoint.
    write_checkpoint`: model, replay buffer and schedule state in one directory renamed into
    place), so a crash, SIGKILL or Ctrl-C never leaves a half-written or mixed checkpoint."""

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

    def start_at(self, timesteps: int) -> None:
        """Count the steps to the next checkpoint from ``timesteps``."""
        self._last = int(timesteps)

    def save(self) -> Path:
        noise = self.model.action_noise
        base = getattr(noise, "noises", [noise])[0] if noise is not None else None
        state = {
            "curriculum_episodes": self.curriculum.episodes if self.curriculum else 0,
            "noise_calls": int(getattr(base, "calls", 0)),
            "wall_clock_s": round(self.wall_offset + time.time() - self._t0, 1),
        }
        return write_checkpoint(self.directory, self.model, state)

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last >= self.save_freq:
            self._last = self.num_timesteps
            self.save()
        return True
