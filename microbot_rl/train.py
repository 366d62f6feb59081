"""Train a low-level navigation policy: ``python -m microbot_rl.train experiment=freespace``.

Every run writes, under its Hydra run dir: ``config.yaml`` (resolved), ``command.txt``,
SB3 logs (``progress.csv``, TensorBoard under ``tb/``), ``learning_curve.csv`` (batched
evaluations, noise on, held-out maps), ``checkpoint/`` (model, replay buffer, schedule state;
rewritten atomically every ``callbacks.checkpoint.save_freq`` steps and on Ctrl-C), and at the
end ``policy.pt`` and ``summary.json``. ``resume=<run_dir>/checkpoint`` continues a run.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import signal
import sys
import time
from pathlib import Path

import hydra
import numpy as np
import pandas as pd
import torch
from hydra.core.hydra_config import HydraConfig
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf
from stable_baselines3 import DDPG, HerReplayBuffer
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import configure
from stable_baselines3.common.noise import VectorizedActionNoise
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv

from microbot_rl.errors import CheckpointError, check_int
from microbot_rl.io import atomic_write, atomic_write_csv
from microbot_rl.nav.callbacks import CheckpointCallback, CurriculumCallback, LowLevelEvalCallback
from microbot_rl.nav.features import VoxelTargetExtractor
from microbot_rl.plots import plot_learning_curve


def _policy_kwargs(cfg: DictConfig) -> dict:
    return {
        "features_extractor_class": VoxelTargetExtractor,
        "features_extractor_kwargs": {
            "sensor_size": int(cfg.sensor.size),
            "arch": cfg.policy.arch,
            "vector_dim": int(cfg.policy.vector_dim),
        },
        "net_arch": list(cfg.policy.net_arch),
        "share_features_extractor": bool(cfg.policy.share_features_extractor),
    }


def build_model(cfg: DictConfig, env) -> DDPG:
    """A fresh DDPG + HER agent as configured."""
    a = cfg.algo
    noise = instantiate(a.noise, seed=cfg.seed)
    if env.num_envs > 1:
        noise = VectorizedActionNoise(noise, env.num_envs)
    return DDPG(
        "MultiInputPolicy",
        env,
        learning_rate=a.learning_rate,
        buffer_size=a.buffer_size,
        learning_starts=a.learning_starts,
        batch_size=a.batch_size,
        tau=a.tau,
        gamma=a.gamma,
        train_freq=a.train_freq,
        gradient_steps=a.gradient_steps,
        action_noise=noise,
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs=dict(a.her),
        policy_kwargs=_policy_kwargs(cfg),
        seed=cfg.seed,
        device="cpu",
    )


def load_checkpoint(directory: Path, env) -> tuple[DDPG, dict]:
    """Model, replay buffer and schedule state of a checkpoint directory."""
    files = [directory / n for n in ("model.zip", "replay_buffer.pkl", "state.json")]
    missing = [str(f) for f in files if not f.is_file()]
    if missing:
        raise CheckpointError(f"resume = {directory}: missing {', '.join(missing)}")
    try:
        model = DDPG.load(files[0], env=env, device="cpu")
        model.load_replay_buffer(files[1])
        state = json.loads(files[2].read_text())
    except Exception as e:
        raise CheckpointError(f"resume = {directory}: unreadable checkpoint ({e})") from e
    model.replay_buffer.truncate_last_trajectory()
    return model, state


def init_weights(model: DDPG, policy_path: Path) -> None:
    """Start from a trained policy's weights (actor, critic and targets), e.g. fine-tuning the
    free-space policy on vessels; the replay buffer and schedules start afresh."""
    from stable_baselines3.td3.policies import MultiInputPolicy

    if not policy_path.is_file():
        raise CheckpointError(f"init_from = {policy_path} does not exist")
    try:
        state = MultiInputPolicy.load(policy_path, device="cpu").state_dict()
        model.policy.load_state_dict(state)
    except Exception as e:
        raise CheckpointError(f"init_from = {policy_path}: not a compatible policy ({e})") from e


def train(cfg: DictConfig, run_dir: Path) -> dict:
    """Train as configured, writing everything under ``run_dir``; returns the summary."""
    run_dir.mkdir(parents=True, exist_ok=True)
    atomic_write(run_dir / "config.yaml", lambda t: OmegaConf.save(cfg, t, resolve=True))
    command = " ".join(["python -m microbot_rl.train", *sys.argv[1:]])
    atomic_write(run_dir / "command.txt", lambda t: t.write_text(command + "\n"))
    torch.set_num_threads(check_int("threads", cfg.threads, 1))
    set_random_seed(cfg.seed)
    total = check_int("total_timesteps", cfg.total_timesteps, 1)
    env = make_vec_env(
        lambda: instantiate(cfg.env), n_envs=check_int("n_envs", cfg.n_envs, 1),
        seed=cfg.seed, vec_env_cls=DummyVecEnv,
    )  # fmt: skip
    curriculum = CurriculumCallback(**cfg.curriculum)
    wall_before = 0.0
    if cfg.resume:
        model, state = load_checkpoint(Path(cfg.resume), env)
        # Continue the learning curve and the wall clock of the run that wrote the checkpoint.
        old_curve = Path(cfg.resume).parent / "learning_curve.csv"
        if old_curve.is_file() and not (run_dir / "learning_curve.csv").exists():
            curve = pd.read_csv(old_curve)  # rows past the checkpoint were lost with the run
            atomic_write_csv(curve[curve.timesteps <= model.num_timesteps],
                             run_dir / "learning_curve.csv")  # fmt: skip
        wall_before = state.get("wall_clock_s", 0.0)
        if not wall_before and old_curve.is_file():
            wall_before = float(pd.read_csv(old_curve)["wall_s"].iloc[-1])
        curriculum.episodes = state["curriculum_episodes"]
        noise = model.action_noise
        for n in getattr(noise, "noises", [noise]):
            n.calls = state["noise_calls"]
    else:
        model = build_model(cfg, env)
        if cfg.init_from:
            init_weights(model, Path(cfg.init_from))
    model.set_logger(configure(str(run_dir), ["stdout", "csv", "tensorboard"]))
    ev = cfg.callbacks.eval
    eval_cb = LowLevelEvalCallback(
        scenes={k: instantiate(v) for k, v in ev.scenes.items()},
        sensor=instantiate(cfg.sensor),
        physics=dataclasses.replace(instantiate(cfg.physics), noise=True),
        curve_path=run_dir / "learning_curve.csv",
        eval_freq=ev.eval_freq, n_episodes=ev.n_episodes, distance=tuple(ev.distance),
        max_steps=ev.max_steps, arrival_threshold=ev.arrival_threshold, curriculum=curriculum,
    )  # fmt: skip
    eval_cb.wall_offset = wall_before
    eval_cb._last = model.num_timesteps  # a resumed run does not re-evaluate at once
    ckpt = CheckpointCallback(
        run_dir / "checkpoint", cfg.callbacks.checkpoint.save_freq, curriculum, wall_before
    )
    # Ctrl-C, and the SIGTERM a scheduler sends before killing a job, both save a checkpoint
    # (a background shell job starts with SIGINT ignored, so it is re-enabled here).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, _interrupt)
    t0 = time.time()
    try:
        model.learn(
            total_timesteps=max(total - model.num_timesteps, 0),
            callback=[curriculum, eval_cb, ckpt],
            log_interval=20,
            progress_bar=bool(cfg.progress_bar),
            reset_num_timesteps=not cfg.resume,
        )
    except KeyboardInterrupt:
        ckpt.save()
        print(f"interrupted: checkpoint saved to {ckpt.directory}; resume={ckpt.directory}")
        raise SystemExit(130) from None
    wall = time.time() - t0
    ckpt.save()
    done_already = eval_cb.rows and eval_cb.rows[-1]["timesteps"] == model.num_timesteps
    final = eval_cb.rows[-1] if done_already else eval_cb.evaluate()
    atomic_write(run_dir / "policy.pt", lambda t: _save_policy(model, t))
    summary = {
        "name": cfg.name,
        "seed": int(cfg.seed),
        "total_timesteps": int(model.num_timesteps),
        "wall_clock_s": round(wall_before + wall, 1),
        "steps_per_s": round(model.num_timesteps / (wall_before + wall), 1),
        "command": command,
        "final_eval": {k: (None if isinstance(v, float) and np.isnan(v) else v)
                       for k, v in final.items()},
        "torch": torch.__version__,
    }  # fmt: skip
    atomic_write(run_dir / "summary.json", lambda t: t.write_text(json.dumps(summary, indent=2)))
    plot_learning_curve(run_dir / "learning_curve.csv", run_dir / "learning_curve.png")
    if cfg.ship_dir:
        ship = Path(cfg.ship_dir)
        ship.mkdir(parents=True, exist_ok=True)
        for name in ("policy.pt", "config.yaml", "command.txt", "summary.json",
                     "learning_curve.csv", "learning_curve.png"):  # fmt: skip
            shutil.copy2(run_dir / name, ship / name)
    return summary


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def _save_policy(model: DDPG, path: Path) -> None:
    """The policy alone (actor, critic and their targets; no optimiser, no replay buffer):
    what is shipped and what evaluation loads with :func:`~microbot_rl.nav.evaluate.load_policy`."""
    model.policy.save(path)


@hydra.main(config_path="../conf", config_name="train", version_base="1.3")
def main(cfg: DictConfig) -> None:
    train(cfg, Path(HydraConfig.get().runtime.output_dir))


if __name__ == "__main__":
    main()
