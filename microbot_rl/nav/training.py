"""Train a low-level navigation policy (``microbot-train experiment=freespace``).

Every run writes, under its Hydra run dir: ``config.yaml`` (resolved, repository paths made
relative), ``command.txt``, ``provenance.json`` (exact command, git commit, library versions,
parent), SB3 logs (``progress.csv``, TensorBoard under ``tb/``), ``learning_curve.csv`` (batched
evaluations, noise on, validation maps), ``checkpoint/step_*`` (model, replay buffer, schedule
state; see :mod:`microbot_rl.nav.checkpoint`) every ``callbacks.checkpoint.save_freq`` steps and
on Ctrl-C/SIGTERM, and at the end ``policy.safetensors`` (the weights, no pickle:
:mod:`microbot_rl.nav.policy`) and ``summary.json``; ``make export-policies`` writes SB3's
``model.zip`` from them on request. ``resume=<run>/checkpoint`` continues a run (its own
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
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import configure
from stable_baselines3.common.noise import VectorizedActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv

from microbot_rl.errors import CheckpointError
from microbot_rl.io import atomic_write, atomic_write_csv
from microbot_rl.nav.algorithms import algorithm_class, algorithm_kwargs, uses_action_noise
from microbot_rl.nav.callbacks import (
    CheckpointCallback,
    CurriculumCallback,
    LowLevelEvalCallback,
    WallClockLimit,
)
from microbot_rl.nav.checkpoint import FILES, latest_checkpoint, read_state
from microbot_rl.nav.config_checks import check_training_config
from microbot_rl.nav.learning_curve import plot_learning_curve
from microbot_rl.nav.policy import WEIGHTS, load_weights, policy_kwargs, save_weights, weights_file
from microbot_rl.nav.replay import NStepHerReplayBuffer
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


def build_model(cfg: DictConfig, env) -> OffPolicyAlgorithm:
    """A fresh agent (``algo.name``: DDPG, TD3 or SAC) with HER, as configured."""
    a = OmegaConf.to_container(cfg.algo, resolve=True)
    name = a.get("name", "ddpg")
    noise = None
    if uses_action_noise(name) and a.get("noise"):
        noise = instantiate(cfg.algo.noise, seed=cfg.seed)
        if env.num_envs > 1:
            noise = VectorizedActionNoise(noise, env.num_envs)
    return algorithm_class(name)(
        "MultiInputPolicy",
        env,
        action_noise=noise,
        replay_buffer_class=NStepHerReplayBuffer,
        replay_buffer_kwargs={**a["her"], "gamma": a.get("gamma", 0.99)},
        policy_kwargs=policy_kwargs(cfg),
        seed=cfg.seed,
        device=cfg.get("device", "auto"),
        **algorithm_kwargs(a),
    )


def load_checkpoint(path: Path, env, cfg: DictConfig) -> tuple[OffPolicyAlgorithm, dict, Path]:
    """Model, replay buffer and schedule state of the newest checkpoint at ``path``."""
    directory = latest_checkpoint(path)
    state = read_state(directory)
    try:
        model = algorithm_class(cfg.algo.get("name", "ddpg")).load(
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


def init_weights(model: OffPolicyAlgorithm, policy_path: Path, algo_name: str) -> None:
    """Start from a trained policy's weights (actor, critic and targets; ``policy_path``: its
    ``policy.safetensors`` or directory), e.g. fine-tuning the free-space policy on vessels;
    the replay buffer and schedules start afresh.

    :raises CheckpointError: naming ``init_from`` and the file if it is missing, a pickle, or
        not a compatible policy
    """
    if policy_path.suffix not in ("", ".safetensors") and not policy_path.is_dir():
        raise CheckpointError(f"init_from = {policy_path}: only {WEIGHTS} (or its directory) is loaded, never a pickle")
    weights = weights_file(policy_path)
    try:
        load_weights(model.policy, weights, algo_name)
    except CheckpointError as e:
        raise CheckpointError(f"init_from = {policy_path}: {e}") from e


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


def train(cfg: DictConfig, run_dir: Path) -> dict:
    """Train as configured, writing everything under ``run_dir``; returns the summary.

    :raises ConfigError: before anything is built or written, for a bad config value
        (:func:`~microbot_rl.nav.config_checks.check_training_config`)
    """
    check_training_config(cfg)
    run_dir.mkdir(parents=True, exist_ok=True)
    resolved = _relative_paths(OmegaConf.to_container(cfg, resolve=True))
    config_text = OmegaConf.to_yaml(OmegaConf.create(resolved))
    atomic_write(run_dir / "config.yaml", lambda t: t.write_text(config_text))
    prov = provenance()
    atomic_write(run_dir / "command.txt", lambda t: t.write_text(prov["command"] + "\n"))
    torch.set_num_threads(cfg.threads)
    set_random_seed(cfg.seed)
    total = cfg.total_timesteps
    algo_name = cfg.algo.get("name", "ddpg")
    env = make_vec_env(
        lambda: instantiate(cfg.env),
        n_envs=cfg.n_envs,
        seed=cfg.seed,
        vec_env_cls=DummyVecEnv,
    )
    curriculum = CurriculumCallback(**cfg.curriculum)
    wall_before = 0.0
    resumed_from = None
    if cfg.resume:
        model, state, resumed_from = load_checkpoint(resolve_repo_path(cfg.resume), env, cfg)
        # Continue the learning curve and the wall clock of the run that wrote the checkpoint.
        old_curve = resumed_from.parent.parent / "learning_curve.csv"
        if old_curve.is_file() and not (run_dir / "learning_curve.csv").exists():
            curve = pd.read_csv(old_curve)  # rows past the checkpoint were lost with the run
            atomic_write_csv(curve[curve.timesteps <= model.num_timesteps], run_dir / "learning_curve.csv")
        wall_before = state.get("wall_clock_s", 0.0)
        curriculum.episodes = state["curriculum_episodes"]
        noise = model.action_noise
        for n in getattr(noise, "noises", [noise]) if noise is not None else []:
            n.calls = state["noise_calls"]
    else:
        model = build_model(cfg, env)
        if cfg.init_from:
            init_weights(model, resolve_repo_path(cfg.init_from), algo_name)
    prov["parent"] = _parent(cfg, resumed_from)
    atomic_write(run_dir / "provenance.json", lambda t: t.write_text(json.dumps(prov, indent=2)))
    model.set_logger(configure(str(run_dir), ["stdout", "csv", "tensorboard"]))
    ev = cfg.callbacks.eval
    # Objects go in as call arguments, not config values (OmegaConf would turn a dataclass
    # such as RobotParams back into a config node).
    evaluator = instantiate(ev.evaluator, _partial_=True)(
        sensor=instantiate(cfg.sensor),
        physics=dataclasses.replace(instantiate(cfg.physics), noise=True),
    )
    eval_cb = LowLevelEvalCallback(evaluator, run_dir / "learning_curve.csv", ev.eval_freq, curriculum)
    eval_cb.wall_offset = wall_before
    eval_cb._last = model.num_timesteps  # a resumed run does not re-evaluate at once
    ckpt = CheckpointCallback(run_dir / "checkpoint", cfg.callbacks.checkpoint.save_freq, curriculum, wall_before)
    callbacks = [curriculum, eval_cb, ckpt]
    if cfg.get("max_wall_clock_s"):
        callbacks.append(WallClockLimit(cfg.max_wall_clock_s, wall_before))
    # Ctrl-C, and the SIGTERM a scheduler sends before killing a job, both save a checkpoint
    # (a background shell job starts with SIGINT ignored, so it is re-enabled here).
    handlers = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, _interrupt)
    t0 = time.time()
    try:
        model.learn(
            total_timesteps=max(total - model.num_timesteps, 0),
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
    done_already = eval_cb.rows and eval_cb.rows[-1]["timesteps"] == model.num_timesteps
    final = eval_cb.rows[-1] if done_already else eval_cb.evaluate()
    atomic_write(run_dir / WEIGHTS, lambda t: save_weights(model.policy, t, algo_name))
    parent_wall = _ancestor_wall_clock(prov["parent"])
    summary = {
        "name": cfg.name,
        "algo": algo_name,
        "seed": int(cfg.seed),
        "total_timesteps": int(model.num_timesteps),
        "wall_clock_s": round(wall_before + wall, 1),
        "steps_per_s": round(model.num_timesteps / max(wall_before + wall, 1e-9), 1),
        # This run plus every warm-start ancestor: the policy's whole training time.
        "training_wall_clock_s": round(wall_before + wall + parent_wall, 1),
        "command": prov["command"],
        "git_commit": prov["git_commit"],
        "parent": prov["parent"],
        "final_eval": {k: (None if isinstance(v, float) and np.isnan(v) else v) for k, v in final.items()},
        "torch": torch.__version__,
    }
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


__all__ = ["FILES", "SHIPPED_FILES", "build_model", "load_checkpoint", "train"]
