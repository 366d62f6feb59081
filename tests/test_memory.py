"""Motion memory (``env.history``): what the history holds, that HER's relabelled samples keep
it consistent with their own transition, that a widened warm start acts as its parent, and that
the batched controller remembers what the env remembers."""

import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env
from hydra.utils import instantiate
from stable_baselines3.common.env_util import make_vec_env

from microbot_rl.control.learned import LearnedController
from microbot_rl.control.rollout import rollout
from microbot_rl.errors import ConfigError
from microbot_rl.nav.agent import build_model, widened_state
from microbot_rl.nav.observation import HISTORY_STEP, MotionHistory, observation_space
from microbot_rl.nav.registration import freespace_env, vessel_env
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.robot import RobotParams, frames
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import StraightVessel
from microbot_rl.world.voxel_sensor import VoxelSensor
from tests.helpers import her_buffer, smoke_cfg

K = 3


def test_history_is_the_body_frame_displacement_and_action():
    rng = np.random.default_rng(0)
    ori = random_axes(rng, 5)
    q1, q2 = frames(ori)
    hist = MotionHistory(K, step_length=0.5)
    pos = rng.normal(size=(5, 3))
    hist.reset(pos)
    assert np.all(hist.features(ori) == 0)  # nothing remembered yet
    # a free step along p, then a step along q1 of half a free step, then held still
    moves = [0.5 * ori, 0.25 * q1, np.zeros((5, 3))]
    actions = [np.full((5, 2), 0.1), np.full((5, 2), -0.5), np.full((5, 2), 1.0)]
    for m, a in zip(moves, actions, strict=True):
        pos = pos + m
        hist.record(pos, a)
    f = hist.features(ori).reshape(5, K, HISTORY_STEP)
    np.testing.assert_allclose(f[:, 0], np.tile([0, 0, 0, 1.0, 1.0], (5, 1)), atol=1e-6)  # held, newest first
    np.testing.assert_allclose(f[:, 1], np.tile([0, 0.5, 0, -0.5, -0.5], (5, 1)), atol=1e-6)
    np.testing.assert_allclose(f[:, 2], np.tile([1.0, 0, 0, 0.1, 0.1], (5, 1)), atol=1e-6)
    # the fourth step pushes the oldest out
    hist.record(pos + q2, np.zeros((5, 2)))
    f = hist.features(ori).reshape(5, K, HISTORY_STEP)
    np.testing.assert_allclose(f[:, 0, :3], np.tile([0, 0, 2.0], (5, 1)), atol=1e-6)
    np.testing.assert_allclose(f[:, 2, 3:], np.full((5, 2), -0.5), atol=1e-6)


def test_history_does_not_depend_on_the_lab_frame():
    """A rotated world gives the same history: the robot reads its own motion."""
    rng = np.random.default_rng(1)
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    rot *= np.sign(np.linalg.det(rot))
    ori = random_axes(rng, 4)
    steps = rng.normal(size=(K, 4, 3))
    a, b = MotionHistory(K, 1.0), MotionHistory(K, 1.0)
    a.reset(np.zeros((4, 3)))
    b.reset(np.zeros((4, 3)))
    pa = pb = np.zeros((4, 3))
    for s in steps:
        pa, pb = pa + s, pb + s @ rot.T
        a.record(pa, np.zeros((4, 2)))
        b.record(pb, np.zeros((4, 2)))
    # the steering frame's q1 is e_z x p: rotations about e_z keep it, others turn it about p
    about_z = np.array([[0.6, -0.8, 0], [0.8, 0.6, 0], [0, 0, 1]])
    c = MotionHistory(K, 1.0)
    c.reset(np.zeros((4, 3)))
    pc = np.zeros((4, 3))
    for s in steps:
        pc = pc + s @ about_z.T
        c.record(pc, np.zeros((4, 2)))
    np.testing.assert_allclose(c.features(ori @ about_z.T), a.features(ori), atol=1e-5)
    fa = a.features(ori).reshape(4, K, HISTORY_STEP)[..., 0]
    fb = b.features(ori @ rot.T).reshape(4, K, HISTORY_STEP)[..., 0]
    np.testing.assert_allclose(fb, fa, atol=1e-5)  # the component along p, whatever q1 is


def test_bad_history_names_the_key():
    with pytest.raises(ConfigError, match=r"env\.history"):
        observation_space(VoxelSensor(), history=-1)


def test_env_with_history_passes_the_checker_and_records_its_steps():
    env = vessel_env(
        [WorldSpec(StraightVessel(25, 60), rbc_fraction=0.05, seed=0)], physics=RobotParams(noise=True), history=K
    )
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=3)
    assert obs["history"].shape == (K * HISTORY_STEP,) and not obs["history"].any()
    for action in ([0.3, -0.2], [1.0, 1.0]):
        before, ori = obs["achieved_goal"].astype(np.float64), obs["observation"].astype(np.float64)
        obs, *_ = env.step(np.array(action, dtype=np.float32))
        p = obs["observation"].astype(np.float64)[None]
        q1, q2 = frames(p)
        move = (obs["achieved_goal"] - before) / env.physics.step_length
        expect = [move @ p[0], move @ q1[0], move @ q2[0], *action]
        np.testing.assert_allclose(obs["history"][:HISTORY_STEP], expect, atol=1e-4)
        assert ori.shape == (3,)


def test_her_samples_keep_the_history_of_their_own_transition(tmp_path):
    """Relabelled or not, a sampled next observation's newest history entry is its own
    transition's displacement and action: HER changes the goal only."""
    cfg = smoke_cfg(tmp_path, "env.max_episode_steps=10", f"env.history={K}", "physics.noise=true")
    env = make_vec_env(lambda: instantiate(cfg.env), n_envs=1, seed=0)
    buf = her_buffer(env, 300, 60)
    s = buf.sample(256)
    o = {k: v.numpy().astype(np.float64) for k, v in s.observations.items()}
    n = {k: v.numpy().astype(np.float64) for k, v in s.next_observations.items()}
    p = n["observation"] / np.linalg.norm(n["observation"], axis=1, keepdims=True)
    q1, q2 = frames(p)
    move = (n["achieved_goal"] - o["achieved_goal"]) / cfg.physics.v_sp / cfg.physics.t_c
    local = np.stack([(move * p).sum(1), (move * q1).sum(1), (move * q2).sum(1)], 1)
    np.testing.assert_allclose(n["history"][:, :3], np.clip(local, -4, 4), atol=2e-3)
    np.testing.assert_allclose(n["history"][:, 3:5], s.actions.numpy(), atol=1e-6)
    # older entries shift by one step (their actions as they were; displacements re-expressed
    # in the new frame, so compared through their length)
    older_n = n["history"][:, HISTORY_STEP:].reshape(-1, K - 1, HISTORY_STEP)
    older_o = o["history"][:, :-HISTORY_STEP].reshape(-1, K - 1, HISTORY_STEP)
    np.testing.assert_allclose(older_n[..., 3:], older_o[..., 3:], atol=1e-6)
    unclipped = np.all(np.abs(older_o[..., :3]) < 3.9, axis=-1) & np.all(np.abs(older_n[..., :3]) < 3.9, axis=-1)
    np.testing.assert_allclose(
        np.linalg.norm(older_n[..., :3], axis=-1)[unclipped], np.linalg.norm(older_o[..., :3], axis=-1)[unclipped], atol=2e-3
    )
    relabelled = np.any(o["desired_goal"] != buf.observations["desired_goal"][:1], axis=1)
    assert relabelled.any()  # some goals were relabelled, and the checks above held for them


def test_widened_warm_start_acts_as_its_parent(tmp_path):
    parent_cfg = smoke_cfg(tmp_path)
    child_cfg = smoke_cfg(tmp_path, f"env.history={K}")
    parent = build_model(parent_cfg, make_vec_env(lambda: instantiate(parent_cfg.env), n_envs=1))
    child = build_model(child_cfg, make_vec_env(lambda: instantiate(child_cfg.env), n_envs=1))
    child.policy.load_state_dict(widened_state(child.policy.state_dict(), parent.policy.state_dict()))
    env = freespace_env(history=K)
    obs, _ = env.reset(seed=0)
    batch = {k: np.repeat(v[None], 8, 0) for k, v in obs.items()}
    batch["history"] = np.random.default_rng(0).uniform(-2, 2, batch["history"].shape).astype(np.float32)
    plain = {k: v for k, v in batch.items() if k != "history"}
    np.testing.assert_array_equal(
        child.policy.predict(batch, deterministic=True)[0], parent.policy.predict(plain, deterministic=True)[0]
    )
    with torch.no_grad():
        a = torch.zeros(8, 2)
        q_child = child.critic(child.policy.obs_to_tensor(batch)[0], a)[0]
        q_parent = parent.critic(parent.policy.obs_to_tensor(plain)[0], a)[0]
    torch.testing.assert_close(q_child, q_parent)


def test_controller_remembers_what_the_env_remembers(tmp_path):
    """The batched controller rebuilds the history from the positions it is shown and the
    actions it returned: equal to a :class:`MotionHistory` fed the rollout's own steps, and
    forgotten at the next rollout."""
    cfg = smoke_cfg(tmp_path, f"env.history={K}")
    model = build_model(cfg, make_vec_env(lambda: instantiate(cfg.env), n_envs=1))
    physics = RobotParams(noise=True)
    ctrl = LearnedController(model.policy, physics)
    seen, actions = [], []
    observe, act = ctrl.observe, ctrl.act

    def spy_observe(pos, ori, voxels, targets):
        obs = observe(pos, ori, voxels, targets)
        seen.append(obs["history"].copy())
        return obs

    def spy_act(pos, ori, voxels, targets):
        u = act(pos, ori, voxels, targets)
        actions.append(np.clip(u, -1, 1))
        return u

    ctrl.observe, ctrl.act = spy_observe, spy_act
    env = freespace_env(physics=physics, history=K)
    starts = np.zeros((2, 3)) + 5.0
    ori = random_axes(np.random.default_rng(0), 2)
    oris: list = []
    targets = lambda pos: pos + 20.0  # noqa: E731
    traj = rollout(ctrl, env.scenes[0], starts, ori, physics, env.sensor, targets, 5, seed=0, record_orientations=oris)
    ref = MotionHistory(K, physics.step_length)
    ref.reset(traj[0])
    assert not seen[0].any()  # a fresh rollout starts with nothing remembered
    for t in range(1, 5):
        ref.record(traj[t], actions[t - 1])
        np.testing.assert_allclose(seen[t], ref.features(oris[t]), atol=1e-6)
    assert seen[4].any()
    rollout(ctrl, env.scenes[0], starts, ori, physics, env.sensor, targets, 1, seed=0)
    assert not seen[-1].any()  # forgotten at the next rollout
