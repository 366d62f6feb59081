"""Train a low-level navigation policy (``microbot-train experiment=freespace``).

Every run writes, under its Hydra run dir: ``config.yaml`` (resolved, repository paths made
relative), ``command.txt``, ``provenance.json`` (exact command, git commit, library versions,
parent), SB3 logs (``progress.csv``, TensorBoard under ``tb/``), ``learning_curve.csv`` (batched
evaluations, noise on, validation maps), ``checkpoint/step_*`` (model, replay buffer, schedule
state; see :mod:`microbot_rl.nav.checkpoint`) every ``callbacks.checkpoint.save_freq`` steps and
on Ctrl-C/SIGTERM, and at the end ``policy.safetensors`` (the weights, no pickle:
:mod:`microbot_rl.nav.policy`) and ``summary.json``; ``make export-policies`` writes SB3's
``model.zip`` from them on request. With a ``guide`` (``guide=sensed``) exploration is guided
(:class:`~microbot_rl.nav.algorithms.GuidedExploration`). ``resume=<run>/checkpoint`` continues a run (its own
checkpoint's pickles); ``init_from=<policy.safetensors or policy dir>`` warm-starts a new one
from a trained policy; with ``ship=true`` the final policy is copied to ``ship_dir``.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import signal
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import configure
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv

from microbot_rl.errors import CheckpointError
from microbot_rl.io import atomic_write, atomic_write_csv
from microbot_rl.nav.agent import build_model, init_weights
from microbot_rl.nav.algorithms import ExplorationGuide, algorithm_class
from microbot_rl.nav.callbacks import (
    CurriculumCallback,
    LowLevelEvalCallback,
    ResumableCheckpoint,
    WallClockLimit,
)
from microbot_rl.nav.checkpoint import FILES, latest_checkpoint, read_state
from microbot_rl.nav.config_checks import check_training_config
from microbot_rl.nav.learning_curve import plot_learning_curve
from microbot_rl.nav.policy import WEIGHTS, save_weights, weights_file
from microbot_rl.provenance import (
    file_hash,
    provenance,
    relative_to_repo,
    resolve_repo_path,
    text_hash,
)

#: What a shipped policy directory holds.
SHIPPED_FILES = (
    WEIGHTS,
    "config.yaml",
    "command.txt",
    "provenance.json",
    "summary.json",
    "learning_curve.csv",
    "learning_curve.png",
)


def load_checkpoint(path: Path, env, cfg: DictConfig, guided: bool = False) -> tuple[OffPolicyAlgorithm, dict, Path]:
    """Model, replay buffer and schedule state of the newest checkpoint at ``path``."""
    directory = latest_checkpoint(path)
    state = read_state(directory)
    try:
        model = algorithm_class(cfg.algo.get("name", "ddpg"), guided).load(
            directory / "model.zip", env=env, device=cfg.get("device", "auto")
        )
        model.load_replay_buffer(directory / "replay_buffer.pkl")
    except Exception as e:
        raise CheckpointError(f"resume = {directory}: unreadable checkpoint ({e})") from e
    if model.num_timesteps != state.get("timesteps"):
        raise CheckpointError(
            f"resume = {directory}: model.zip is at step {model.num_timesteps} but state.json "
            f"records {state.get('timesteps')}; the checkpoint is inconsistent"
        )
    buffer = model.replay_buffer
    # The buffer's own settings come back from the pickle: a config that asks for others
    # would be silently ignored.
    defaults = {"n_steps": 1, "held_share": 0.0, "held_step": 1.0}
    want = {f"algo.her.{k}": cfg.algo.her.get(k, v) for k, v in defaults.items()}
    have = {f"algo.her.{k}": getattr(buffer, k, v) for k, v in defaults.items()}
    if want["algo.her.n_steps"] > 1:
        want["algo.gamma"], have["algo.gamma"] = cfg.algo.gamma, getattr(buffer, "gamma", None)
    differ = [f"{k} = {want[k]} (the buffer's: {have[k]})" for k in want if want[k] != have[k]]
    if differ:
        raise CheckpointError(f"resume = {directory}: the config asks " + ", ".join(differ))
    buffer.truncate_last_trajectory()
    return model, state, directory


def _parent(cfg: DictConfig, resumed_from: Path | None) -> dict[str, Any] | None:
    """The run this one continues (``resume``) or starts from (``init_from``)."""
    if resumed_from is not None:
        run = resumed_from.parent.parent
        kind, ref = "resume", resumed_from
    elif cfg.init_from:
        ref = weights_file(resolve_repo_path(cfg.init_from))
        run = ref.parent
        kind = "warm_start"
    else:
        return None
    out: dict[str, Any] = {"kind": kind, "path": relative_to_repo(ref)}
    if (run / "config.yaml").is_file():
        out["config_hash"] = text_hash((run / "config.yaml").read_text())
    if (run / "command.txt").is_file():
        out["command"] = (run / "command.txt").read_text().strip()
    if kind == "warm_start":
        out["policy_hash"] = file_hash(ref)
    if (run / "summary.json").is_file():
        s = json.loads((run / "summary.json").read_text())
        out["total_timesteps"] = s.get("total_timesteps")
        out["training_wall_clock_s"] = s.get("training_wall_clock_s", s.get("wall_clock_s"))
        out["parent"] = s.get("parent")
    elif (run / "provenance.json").is_file():  # an interrupted run: no summary yet
        out["parent"] = json.loads((run / "provenance.json").read_text()).get("parent")
    return out


def _ancestor_wall_clock(parent: dict[str, Any] | None) -> float:
    """Training time of the warm-start ancestors (a resumed run's own earlier time is already
    in its checkpoint's wall clock)."""
    if parent is None:
        return 0.0
    if parent["kind"] == "resume":
        return _ancestor_wall_clock(parent.get("parent"))
    return float(parent.get("training_wall_clock_s") or 0.0)


def _relative_paths(node: Any) -> Any:
    """Every string in a config that is a path inside the repository, made relative to it."""
    if isinstance(node, dict):
        return {k: _relative_paths(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_relative_paths(v) for v in node]
    if isinstance(node, str) and node.startswith("/"):
        return relative_to_repo(node)
    return node


def train(cfg: DictConfig, run_dir: Path, guide: ExplorationGuide | None = None) -> dict:
    """Train as configured, writing everything under ``run_dir``; returns the summary.

    :param guide: guided exploration (the config's ``guide``, built by the caller: a guide is a
        controller's, :mod:`microbot_rl.control.guide`); None: the algorithm's own exploration

    :raises ConfigError: before anything is built or written, for a bad config value
        (:func:`~microbot_rl.nav.config_checks.check_training_config`)
    """
    check_training_config(cfg)
    prov = _write_run_header(cfg, run_dir)
    torch.set_num_threads(cfg.threads)
    set_random_seed(cfg.seed)
    env = make_vec_env(
        lambda: instantiate(cfg.env),
        n_envs=cfg.n_envs,
        seed=cfg.seed,
        vec_env_cls=DummyVecEnv,
    )
    curriculum = CurriculumCallback(**cfg.curriculum)
    model, wall_before, resumed_from = _restore_or_build(cfg, env, run_dir, curriculum, guide is not None)
    if guide is not None:
        model.guide = guide
    prov["parent"] = _parent(cfg, resumed_from)
    atomic_write(run_dir / "provenance.json", lambda t: t.write_text(json.dumps(prov, indent=2)))
    model.set_logger(configure(str(run_dir), ["stdout", "csv", "tensorboard"]))
    callbacks, ckpt, eval_cb = _callbacks(cfg, run_dir, model, curriculum, wall_before)
    wall = _learn_saving_on_signal(model, callbacks, ckpt, cfg)
    return _finish(cfg, run_dir, model, eval_cb, prov, wall_before + wall)


def _write_run_header(cfg: DictConfig, run_dir: Path) -> dict[str, Any]:
    """Write ``config.yaml`` (resolved, repository paths relative) and ``command.txt``; returns
    the run's provenance (its ``parent`` still to be filled in)."""
    run_dir.mkdir(parents=True, exist_ok=True)
    resolved = _relative_paths(OmegaConf.to_container(cfg, resolve=True))
    config_text = OmegaConf.to_yaml(OmegaConf.create(resolved))
    atomic_write(run_dir / "config.yaml", lambda t: t.write_text(config_text))
    prov = provenance()
    atomic_write(run_dir / "command.txt", lambda t: t.write_text(prov["command"] + "\n"))
    return prov


def _restore_or_build(
    cfg: DictConfig, env, run_dir: Path, curriculum: CurriculumCallback, guided: bool
) -> tuple[OffPolicyAlgorithm, float, Path | None]:
    """The agent, the seconds it has trained already and the checkpoint it resumes (None for a
    new run): the newest checkpoint of ``resume`` with its learning curve, curriculum and noise
    schedule, else a fresh agent (warm-started from ``init_from`` if given)."""
    if not cfg.resume:
        model = build_model(cfg, env, guided)
        if cfg.init_from:
            init_weights(model, resolve_repo_path(cfg.init_from), cfg.algo.get("name", "ddpg"))
        return model, 0.0, None
    model, state, resumed_from = load_checkpoint(resolve_repo_path(cfg.resume), env, cfg, guided)
    # Continue the learning curve and the wall clock of the run that wrote the checkpoint.
    old_curve = resumed_from.parent.parent / "learning_curve.csv"
    if old_curve.is_file() and not (run_dir / "learning_curve.csv").exists():
        curve = pd.read_csv(old_curve)  # rows past the checkpoint were lost with the run
        atomic_write_csv(curve[curve.timesteps <= model.num_timesteps], run_dir / "learning_curve.csv")
    curriculum.episodes = state["curriculum_episodes"]
    noise = model.action_noise
    for n in getattr(noise, "noises", [noise]) if noise is not None else []:
        n.calls = state["noise_calls"]
    return model, state.get("wall_clock_s", 0.0), resumed_from


def _callbacks(
    cfg: DictConfig, run_dir: Path, model: OffPolicyAlgorithm, curriculum: CurriculumCallback, wall_before: float
) -> tuple[list[BaseCallback], ResumableCheckpoint, LowLevelEvalCallback]:
    """The curriculum, the learning-curve evaluation, the checkpoints and the wall-clock limit,
    with their clocks continuing the ``wall_before`` seconds trained already."""
    ev = cfg.callbacks.eval
    # Objects go in as call arguments, not config values (OmegaConf would turn a dataclass
    # such as RobotParams back into a config node).
    evaluator = instantiate(ev.evaluator, _partial_=True)(
        sensor=instantiate(cfg.sensor),
        physics=dataclasses.replace(instantiate(cfg.physics), noise=True),
    )
    eval_cb = LowLevelEvalCallback(evaluator, run_dir / "learning_curve.csv", ev.eval_freq, curriculum)
    eval_cb.wall_offset = wall_before
    eval_cb.start_at(model.num_timesteps)  # a resumed run does not re-evaluate at once
    ckpt = ResumableCheckpoint(run_dir / "checkpoint", cfg.callbacks.checkpoint.save_freq, curriculum, wall_before)
    callbacks = [curriculum, eval_cb, ckpt]
    if cfg.get("max_wall_clock_s"):
        callbacks.append(WallClockLimit(cfg.max_wall_clock_s, wall_before))
    return callbacks, ckpt, eval_cb


def _learn_saving_on_signal(
    model: OffPolicyAlgorithm, callbacks: list[BaseCallback], ckpt: ResumableCheckpoint, cfg: DictConfig
) -> float:
    """Learn up to ``total_timesteps`` and save the final checkpoint; returns the seconds it
    took. Ctrl-C, and the SIGTERM a scheduler sends before killing a job, both save a
    checkpoint and exit with status 130."""
    # A background shell job starts with SIGINT ignored, so it is re-enabled here.
    handlers = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, _interrupt)
    t0 = time.time()
    try:
        model.learn(
            total_timesteps=max(cfg.total_timesteps - model.num_timesteps, 0),
            callback=callbacks,
            log_interval=20,
            progress_bar=bool(cfg.progress_bar),
            reset_num_timesteps=not cfg.resume,
        )
    except KeyboardInterrupt:
        # A repeated Ctrl-C or SIGTERM must not cut this checkpoint short: it is ignored
        # until the save is done (SIGKILL still stops it; the last periodic one is whole).
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        saved = ckpt.save()
        print(f"interrupted: checkpoint saved to {saved}; resume={saved.parent}")
        raise SystemExit(130) from None
    finally:
        signal.signal(signal.SIGINT, handlers[0])
        signal.signal(signal.SIGTERM, handlers[1])
    wall = time.time() - t0
    ckpt.save()
    return wall


def _finish(
    cfg: DictConfig, run_dir: Path, model: OffPolicyAlgorithm, eval_cb: LowLevelEvalCallback, prov: dict, wall: float
) -> dict:
    """The final evaluation (unless the last one was at this step), ``policy.safetensors``,
    ``summary.json`` and the learning-curve plot, then the copy to ``ship_dir``
    with ``ship=true``; returns the summary. ``wall``: seconds this run and the runs it resumes
    trained."""
    done_already = eval_cb.rows and eval_cb.rows[-1]["timesteps"] == model.num_timesteps
    final = eval_cb.rows[-1] if done_already else eval_cb.evaluate()
    atomic_write(run_dir / WEIGHTS, lambda t: save_weights(model.policy, t, cfg.algo.get("name", "ddpg")))
    summary = {
        "name": cfg.name,
        "algo": cfg.algo.get("name", "ddpg"),
        "seed": int(cfg.seed),
        "total_timesteps": int(model.num_timesteps),
        "wall_clock_s": round(wall, 1),
        "steps_per_s": round(model.num_timesteps / max(wall, 1e-9), 1),
        # This run plus every warm-start ancestor: the policy's whole training time.
        "training_wall_clock_s": round(wall + _ancestor_wall_clock(prov["parent"]), 1),
        "command": prov["command"],
        "git_commit": prov["git_commit"],
        "parent": prov["parent"],
        "final_eval": {k: (None if isinstance(v, float) and np.isnan(v) else v) for k, v in final.items()},
        "torch": torch.__version__,
    }
    guide = getattr(model, "guide", None)
    if guide is not None:  # this run's guided control steps and detours (a resume counts anew)
        summary["guide"] = {"guided_steps": int(guide.guided_steps), "detours": int(getattr(guide, "detours", 0))}
    atomic_write(run_dir / "summary.json", lambda t: t.write_text(json.dumps(summary, indent=2)))
    plot_learning_curve(run_dir / "learning_curve.csv", run_dir / "learning_curve.png")
    where = run_dir
    if cfg.ship:
        where = resolve_repo_path(cfg.ship_dir)
        where.mkdir(parents=True, exist_ok=True)
        for name in SHIPPED_FILES:
            shutil.copy2(run_dir / name, where / name)
    scores = ", ".join(f"{k} {v:.3f}" for k, v in final.items() if k.endswith("/success") and v is not None)
    print(f"policy: {relative_to_repo(where / WEIGHTS)} | final evaluation: {scores}")
    return summary


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


__all__ = ["FILES", "SHIPPED_FILES", "load_checkpoint", "train"]
