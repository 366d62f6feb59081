"""Guided exploration (``guide=sensed``): a stalled training robot acts, for a few control
steps, for a carrot on the route the sensed recovery rule plans; those transitions are stored
with the episode's own goal; a progressing robot is never guided; the guide is not saved with
the model, and training with a guide runs end to end."""

import json

import numpy as np
import pytest
import torch
from hydra.utils import instantiate
from stable_baselines3.common.env_util import make_vec_env

from microbot_rl.control.guide import SensedGuide
from microbot_rl.errors import ConfigError
from microbot_rl.nav.agent import build_model
from microbot_rl.nav.algorithms import GuidedDDPG
from microbot_rl.nav.training import train
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import StraightVessel
from tests.helpers import smoke_cfg
from tests.test_hierarchy import WALL

GOAL = np.array([[0.0, 0.0, 37.0], [0.0, 0.0, 37.0]])


def _wall_scene() -> Scene:
    return Scene(StraightVessel(14.0, 60.0), WALL, [[0, 0, 1.0]] * 6, [1.5] * 6)


def test_a_stalled_robot_is_guided_round_the_cells_and_a_progressing_one_never():
    scene = _wall_scene()
    guide = SensedGuide(window=5, detour_steps=4)
    held = np.array([0.0, 0.0, 22.0])  # robot 0 pressed on the wall of RBCs; robot 1 closes in
    out = [guide.targets(np.array([held, [0.0, 0.0, 5.0 + 2.0 * k]]), GOAL, lambda i: scene) for k in range(12)]
    guided = [np.isfinite(t[0, 0]) for t in out]
    first = guided.index(True)
    assert first == guide.window  # a full window without progress, then the guided detour
    carrot = out[first][0]
    assert not scene.blocked(carrot[None])[0]
    assert np.linalg.norm(carrot - held) <= guide.sensed_range + 1e-9
    assert carrot[1] > 2.0  # heading for the gap at 7 < y < 13, not into the cells
    assert sum(guided) == guide.detour_steps and guide.guided_steps == guide.detour_steps
    assert not any(np.isfinite(t[1, 0]) for t in out)


def test_a_new_goal_starts_a_new_watch():
    scene = _wall_scene()
    guide = SensedGuide(window=5, detour_steps=4)
    held = np.array([[0.0, 0.0, 22.0]])
    for k in range(12):  # every step a new episode: never a full window
        out = guide.targets(held, GOAL[:1] + np.array([0.0, 0.0, 0.01 * k]), lambda i: scene)
        assert not np.isfinite(out).any()


def test_bad_guide_settings_name_their_key():
    with pytest.raises(ConfigError, match=r"guide\.share"):
        SensedGuide(share=1.5)
    with pytest.raises(ConfigError, match=r"guide\.window"):
        SensedGuide(window=0)


class _Fixed:
    """A guide that always names one target for env 0."""

    guided_steps = 0

    def __init__(self, target):
        self.target = np.asarray(target, dtype=np.float64)

    def targets(self, position, goal, scene_of):
        assert scene_of(0) is not None  # the env's current scene is reachable
        out = np.full((len(goal), 3), np.nan)
        out[0] = self.target
        self.guided_steps += 1
        return out


def test_a_guided_action_is_the_actor_s_for_the_guide_s_target_stored_with_the_episode_goal(tmp_path):
    cfg = smoke_cfg(tmp_path, "algo.learning_starts=0")
    env = make_vec_env(lambda: instantiate(cfg.env), n_envs=1, seed=0)
    model = build_model(cfg, env, guided=True)
    assert isinstance(model, GuidedDDPG)
    model.guide = _Fixed([5.0, -3.0, 20.0])
    model._setup_learn(10)
    obs = model._last_obs
    _, buffer_action = model._sample_action(0, model.action_noise, 1)
    shown = {k: v.copy() for k, v in obs.items()}
    shown["desired_goal"][0] = model.guide.target
    want, _ = model.predict(shown, deterministic=True)
    np.testing.assert_allclose(buffer_action, model.policy.scale_action(want), atol=1e-6)
    unguided, _ = model.predict(obs, deterministic=True)
    assert not np.allclose(want, unguided)  # the guide's target changed the action
    # The steps are stored with the episode's own goal (no gradient steps: the buffer holds
    # no finished episode to sample yet).
    model.gradient_steps = 0
    model.learn(3)
    assert model.guide.guided_steps >= 4
    stored = model.replay_buffer.observations["desired_goal"][: model.replay_buffer.pos, 0]
    assert not np.any(np.all(np.isclose(stored, model.guide.target), axis=1))
    # The guide is not saved with the model.
    model.save(tmp_path / "model.zip")
    loaded = GuidedDDPG.load(tmp_path / "model.zip", env=env)
    assert loaded.guide is None
    for a, b in zip(model.policy.parameters(), loaded.policy.parameters(), strict=True):
        assert torch.equal(a, b)


def test_training_with_the_sensed_guide_runs_and_records_its_detours(tmp_path):
    cfg = smoke_cfg(tmp_path, "guide=sensed", "guide.window=3", "guide.min_progress=3.0")
    summary = train(cfg, tmp_path / "run", instantiate(cfg.guide))
    assert summary["guide"]["guided_steps"] > 0
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["guide"] == summary["guide"]
