"""Learning end to end: learn -> save -> load -> same actions, the Hydra training app, resume.

Tests that only read a trained run use the session's one smoke training (``smoke_training`` in
conftest.py); the resume tests train runs of their own.
"""

import dataclasses
import json

import numpy as np
import pandas as pd
import pytest
from hydra.utils import instantiate
from omegaconf import OmegaConf
from stable_baselines3 import DDPG
from stable_baselines3.common.env_util import make_vec_env

from microbot_rl.errors import CheckpointError
from microbot_rl.evaluation.lowlevel import evaluate_lowlevel
from microbot_rl.nav.checkpoint import latest_checkpoint
from microbot_rl.nav.policy import WEIGHTS, load_policy
from microbot_rl.nav.training import SHIPPED_FILES, train
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import FreeSpace
from tests.helpers import CONF, SmokeTraining, smoke_cfg

__all__ = ["CONF", "smoke_cfg"]  # test_experiments imports these from here


def test_smoke_training_run_writes_everything(smoke_training: SmokeTraining):
    run, ship, summary = smoke_training
    for name in (
        "config.yaml",
        "command.txt",
        "provenance.json",
        "progress.csv",
        "learning_curve.csv",
        "learning_curve.png",
        WEIGHTS,
        "summary.json",
    ):
        assert (run / name).is_file(), name
    assert not (run / "policy.pt").exists() and not (run / "model.zip").exists()  # no pickled policy
    ckpt = latest_checkpoint(run / "checkpoint")
    assert ckpt.name == "step_0000000300"
    for name in ("model.zip", "replay_buffer.pkl", "state.json"):
        assert (ckpt / name).is_file()
    assert summary["total_timesteps"] == 300 and summary["algo"] == "ddpg"
    curve = pd.read_csv(run / "learning_curve.csv")
    assert {"timesteps", "free/success", "curriculum_fraction"} <= set(curve.columns)
    # eval_freq 200 of 300 steps: one evaluation on the way, one at the end
    assert curve.timesteps.tolist() == [200, 300]
    assert summary["final_eval"]["free/success"] == curve["free/success"].iloc[-1]
    # A fresh run: no parent; the repository root is stored relative.
    prov = json.loads((run / "provenance.json").read_text())
    assert prov["parent"] is None and summary["parent"] is None
    assert prov["versions"]["torch"] == summary["torch"]
    assert OmegaConf.load(run / "config.yaml").paths.root == "."
    # Shipping copies the run's files byte for byte.
    for name in SHIPPED_FILES:
        assert (ship / name).read_bytes() == (run / name).read_bytes(), name


def test_shipped_policy_evaluates_like_the_run_and_reproducibly(smoke_training: SmokeTraining):
    shipped, from_run = load_policy(smoke_training.ship), load_policy(smoke_training.run)
    assert (shipped.sensor.size, shipped.sensor.voxel_width) == (11, 2.5)
    assert shipped.physics.noise is False  # trained as configured (noise off)

    def score(pol) -> tuple:
        r = evaluate_lowlevel(
            pol, Scene(FreeSpace()), pol.sensor, pol.physics, n_episodes=6, distance=(4.0, 8.0), max_steps=20, seed=3
        )
        return dataclasses.astuple(r)  # NaN steps when none arrived: compared as equal below

    first = score(shipped)
    assert first[0] == 6
    np.testing.assert_equal(score(shipped), first)  # reproducible from its seed
    np.testing.assert_equal(score(from_run), first)  # the shipped copy is the run's policy


def test_resume_continues_the_schedule(tmp_path, smoke_training: SmokeTraining):
    first = smoke_training.run
    state = json.loads((latest_checkpoint(first / "checkpoint") / "state.json").read_text())
    assert state["timesteps"] == 300 and state["curriculum_episodes"] > 0
    second = tmp_path / "b"
    summary = train(smoke_cfg(tmp_path, f"resume={first / 'checkpoint'}", "total_timesteps=500"), second)
    assert summary["total_timesteps"] == 500
    resumed = json.loads((latest_checkpoint(second / "checkpoint") / "state.json").read_text())
    assert resumed["curriculum_episodes"] > state["curriculum_episodes"]
    assert resumed["noise_calls"] > state["noise_calls"]
    assert summary["parent"]["kind"] == "resume"
    assert summary["parent"]["total_timesteps"] == 300
    # The learning curve continues the first run's rows.
    curve = pd.read_csv(second / "learning_curve.csv")
    assert curve.timesteps.tolist()[:2] == [200, 300] and curve.timesteps.iloc[-1] == 500
    assert curve.timesteps.is_monotonic_increasing


def test_resume_from_missing_or_corrupt_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(CheckpointError, match="missing"):
        train(smoke_cfg(tmp_path, f"resume={tmp_path / 'nowhere'}"), tmp_path / "r1")
    bad = tmp_path / "bad"
    bad.mkdir()
    for name in ("model.zip", "replay_buffer.pkl", "state.json"):
        (bad / name).write_bytes(b"garbage")
    with pytest.raises(CheckpointError, match="unreadable"):
        train(smoke_cfg(tmp_path, f"resume={bad}"), tmp_path / "r2")
    with pytest.raises(CheckpointError, match=r"(does|do) not exist"):
        load_policy(tmp_path / "nowhere")
    with pytest.raises(CheckpointError, match=r"^init_from = .*none\.pt: only policy\.safetensors"):
        train(smoke_cfg(tmp_path, f"init_from={tmp_path / 'none.pt'}"), tmp_path / "r3")
    with pytest.raises(
        CheckpointError, match=r"^init_from = .*nowhere: policy weights .*nowhere/policy\.safetensors do not exist"
    ):
        train(smoke_cfg(tmp_path, f"init_from={tmp_path / 'nowhere'}"), tmp_path / "r4")


def test_learn_save_load_gives_identical_deterministic_actions(tmp_path, smoke_training: SmokeTraining):
    cfg = smoke_cfg(tmp_path)
    env = make_vec_env(lambda: instantiate(cfg.env), n_envs=1, seed=0)
    ckpt = latest_checkpoint(smoke_training.run / "checkpoint")
    model = DDPG.load(ckpt / "model.zip", env=env, device="cpu")
    obs = env.reset()
    batch = {k: np.repeat(v, 4, axis=0) for k, v in obs.items()}
    batch["desired_goal"] = batch["desired_goal"] + np.arange(4)[:, None] * 3.0
    before, _ = model.predict(batch, deterministic=True)
    assert before.shape == (4, 2) and np.all(np.abs(before) <= 1.0)
    assert len(np.unique(before.round(6), axis=0)) > 1  # the action depends on the target
    model.save(tmp_path / "m.zip")
    loaded = DDPG.load(tmp_path / "m.zip", env=env, device="cpu")
    after, _ = loaded.predict(batch, deterministic=True)
    np.testing.assert_array_equal(before, after)
    # The shipped form (policy only, written at the same final step) acts the same.
    shipped = load_policy(smoke_training.ship)
    np.testing.assert_array_equal(shipped.predict(batch, deterministic=True)[0], before)
    # Actor and critic own separate conv trunks (the authors' design, SB3's default): a
    # deliberate choice, so a config change that shares them fails here.
    pol = loaded.policy
    assert pol.actor.features_extractor is not pol.critic.features_extractor


def test_a_crash_while_writing_a_checkpoint_leaves_the_previous_one_whole(
    tmp_path, smoke_training: SmokeTraining, monkeypatch
):
    """A SIGKILL at any moment: the newest complete step_* directory is what resumes, with a
    model, replay buffer and schedule of the same step; a half-written one is invisible."""
    import shutil

    from microbot_rl.nav.checkpoint import write_checkpoint

    root = tmp_path / "checkpoint"
    shutil.copytree(latest_checkpoint(smoke_training.run / "checkpoint"), root / "step_0000000300")
    env = make_vec_env(lambda: instantiate(smoke_cfg(tmp_path).env), n_envs=1, seed=0)
    model = DDPG.load(root / "step_0000000300" / "model.zip", env=env, device="cpu")
    model.num_timesteps = 400

    def killed(*args, **kwargs):
        raise KeyboardInterrupt("killed while writing the replay buffer")

    monkeypatch.setattr(model, "save_replay_buffer", killed)
    with pytest.raises(KeyboardInterrupt):
        write_checkpoint(root, model, {"curriculum_episodes": 1, "noise_calls": 1})
    assert latest_checkpoint(root).name == "step_0000000300"
    assert sorted(p.name for p in root.iterdir()) == ["step_0000000300"]


def test_a_repeated_signal_does_not_cut_the_interrupt_checkpoint_short(tmp_path, monkeypatch, smoke_training: SmokeTraining):
    import os
    import signal

    from microbot_rl.nav import callbacks
    from microbot_rl.nav.checkpoint import read_state

    real, calls = callbacks.write_checkpoint, []

    def signalled(directory, model, state):
        # The first periodic save is where the SIGTERM comes; the interrupt's save gets another.
        calls.append(model.num_timesteps)
        os.kill(os.getpid(), signal.SIGTERM)
        return real(directory, model, state)

    monkeypatch.setattr(callbacks, "write_checkpoint", signalled)
    before = signal.getsignal(signal.SIGTERM)
    scenes = smoke_training.run.parent / "scenes"  # the smoke run's maps, not built again
    with pytest.raises(SystemExit) as e:
        train(smoke_cfg(tmp_path, f"paths.scene_dir={scenes}"), tmp_path / "run")
    assert e.value.code == 130 and calls == [200, 200]
    assert read_state(latest_checkpoint(tmp_path / "run" / "checkpoint"))["timesteps"] == 200
    assert signal.getsignal(signal.SIGTERM) is before  # the caller's handlers are back


def test_a_checkpoint_whose_files_disagree_on_the_step_is_refused(tmp_path, smoke_training: SmokeTraining):
    import shutil

    ckpt = tmp_path / "step_0000000300"
    shutil.copytree(latest_checkpoint(smoke_training.run / "checkpoint"), ckpt)
    state = json.loads((ckpt / "state.json").read_text())
    (ckpt / "state.json").write_text(json.dumps({**state, "timesteps": 200}))
    with pytest.raises(CheckpointError, match="inconsistent"):
        train(smoke_cfg(tmp_path, f"resume={ckpt}", "total_timesteps=400"), tmp_path / "r")
