"""Learning end to end: learn -> save -> load -> same actions, the Hydra training app, resume."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import open_dict
from stable_baselines3 import DDPG

from microbot_rl.errors import CheckpointError
from microbot_rl.evaluation.lowlevel import evaluate_lowlevel
from microbot_rl.nav.checkpoint import latest_checkpoint
from microbot_rl.nav.policy import load_policy
from microbot_rl.nav.training import build_model, train

CONF = str(Path(__file__).resolve().parents[1] / "conf")


def smoke_cfg(tmp_path: Path, *overrides: str):
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose("train", overrides=["experiment=smoke", *overrides], return_hydra_config=True)
    with open_dict(cfg):
        # Outside a Hydra run the hydra: interpolations have no runtime; pin the paths.
        cfg.paths.root = str(Path(CONF).parent)
        cfg.paths.output_dir = str(tmp_path)
        cfg.paths.scene_dir = str(tmp_path / "scenes")
        del cfg.hydra
    return cfg


def test_smoke_training_run_writes_everything(tmp_path):
    run = tmp_path / "run"
    summary = train(smoke_cfg(tmp_path, "ship=true", "ship_dir=" + str(tmp_path / "ship")), run)
    for name in ("config.yaml", "command.txt", "provenance.json", "progress.csv",
                 "learning_curve.csv", "learning_curve.png", "policy.pt",
                 "summary.json"):  # fmt: skip
        assert (run / name).is_file(), name
    ckpt = latest_checkpoint(run / "checkpoint")
    assert ckpt.name == "step_0000000300"
    for name in ("model.zip", "replay_buffer.pkl", "state.json"):
        assert (ckpt / name).is_file()
    assert summary["total_timesteps"] == 300
    curve = pd.read_csv(run / "learning_curve.csv")
    assert {"timesteps", "free/success", "curriculum_fraction"} <= set(curve.columns)
    assert (tmp_path / "ship" / "policy.pt").is_file()
    # The shipped directory is loadable and evaluates in lockstep.
    pol = load_policy(tmp_path / "ship")
    from microbot_rl import FreeSpace, Scene

    r = evaluate_lowlevel(pol, Scene(FreeSpace()), pol.sensor, pol.physics, n_episodes=6,
                          max_steps=5)  # fmt: skip
    assert r.n_episodes == 6 and 0.0 <= r.success_fraction <= 1.0


def test_resume_continues_the_schedule(tmp_path):
    first = tmp_path / "a"
    train(smoke_cfg(tmp_path), first)
    state = json.loads((latest_checkpoint(first / "checkpoint") / "state.json").read_text())
    assert state["timesteps"] == 300 and state["curriculum_episodes"] > 0
    second = tmp_path / "b"
    summary = train(
        smoke_cfg(tmp_path, f"resume={first / 'checkpoint'}", "total_timesteps=500"), second
    )
    assert summary["total_timesteps"] == 500
    resumed = json.loads((latest_checkpoint(second / "checkpoint") / "state.json").read_text())
    assert resumed["curriculum_episodes"] > state["curriculum_episodes"]
    assert resumed["noise_calls"] > state["noise_calls"]


def test_resume_from_missing_or_corrupt_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(CheckpointError, match="missing"):
        train(smoke_cfg(tmp_path, f"resume={tmp_path / 'nowhere'}"), tmp_path / "r1")
    bad = tmp_path / "bad"
    bad.mkdir()
    for name in ("model.zip", "replay_buffer.pkl", "state.json"):
        (bad / name).write_bytes(b"garbage")
    with pytest.raises(CheckpointError, match="unreadable"):
        train(smoke_cfg(tmp_path, f"resume={bad}"), tmp_path / "r2")
    with pytest.raises(CheckpointError, match="does not exist"):
        load_policy(tmp_path / "nowhere")
    with pytest.raises(CheckpointError, match="init_from"):
        train(smoke_cfg(tmp_path, f"init_from={tmp_path / 'none.pt'}"), tmp_path / "r3")


def test_learn_save_load_gives_identical_deterministic_actions(tmp_path):
    from hydra.utils import instantiate
    from stable_baselines3.common.env_util import make_vec_env

    cfg = smoke_cfg(tmp_path)
    env = make_vec_env(lambda: instantiate(cfg.env), n_envs=1, seed=0)
    model = build_model(cfg, env)
    model.learn(250)
    obs = env.reset()
    batch = {k: np.repeat(v, 4, axis=0) for k, v in obs.items()}
    batch["desired_goal"] = batch["desired_goal"] + np.arange(4)[:, None] * 3.0
    before, _ = model.predict(batch, deterministic=True)
    model.save(tmp_path / "m.zip")
    loaded = DDPG.load(tmp_path / "m.zip", env=env, device="cpu")
    after, _ = loaded.predict(batch, deterministic=True)
    np.testing.assert_array_equal(before, after)
    assert np.all(np.abs(before) <= 1.0)
    # The shipped form (policy only) acts the same.
    model.policy.save(tmp_path / "policy.pt")
    shipped = type(model.policy).load(tmp_path / "policy.pt", device="cpu")
    np.testing.assert_array_equal(shipped.predict(batch, deterministic=True)[0], before)
    # Actor and critic own separate conv trunks (the authors' design, SB3's default): a
    # deliberate choice, so a config change that shares them fails here.
    pol = loaded.policy
    assert pol.actor.features_extractor is not pol.critic.features_extractor
