"""The goal-conditioned task, env, features extractor, noise and curriculum."""

import math

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import microbot_rl
from microbot_rl import ConfigError, FreeSpace, Scene, StraightVessel, place_rbcs
from microbot_rl.nav.callbacks import curriculum_fraction
from microbot_rl.nav.env import MicrobotNavEnv
from microbot_rl.nav.features import (
    TARGET_CLIP,
    TARGET_SCALE,
    VoxelTargetExtractor,
    robot_frame_target,
    unpack_bits,
)
from microbot_rl.nav.noise import DecayingOUNoise
from microbot_rl.nav.observation import pack_voxels, unpack_voxels
from microbot_rl.nav.task import ReachTarget
from microbot_rl.world.robot import frames


@pytest.fixture(scope="module")
def env() -> MicrobotNavEnv:
    scenes = [place_rbcs(StraightVessel(25, 100), 0.1, seed=0), Scene(FreeSpace(50.0))]
    return MicrobotNavEnv(scenes, task=ReachTarget(3.0, 2.0, 30.0))


def test_env_passes_gymnasium_and_sb3_checkers(env):
    gym_check_env(env, skip_render_check=True)
    sb3_check_env(env, warn=False)


def test_registered_ids_make_envs():
    assert len(microbot_rl.ENV_IDS) == 3
    for env_id in microbot_rl.ENV_IDS:
        e = gym.make(env_id)
        obs, _ = e.reset(seed=0)
        assert e.observation_space.contains(obs)


def test_seeded_rollout_is_deterministic(env):
    def rollout(seed):
        obs, _ = env.reset(seed=seed)
        out = [obs["achieved_goal"].copy()]
        rng = np.random.default_rng(0)
        for _ in range(30):
            obs, *_ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
            out.append(obs["achieved_goal"].copy())
        return np.array(out), obs["desired_goal"].copy()

    (a, ta), (b, tb), (c, _) = rollout(3), rollout(3), rollout(4)
    assert np.array_equal(a, b) and np.array_equal(ta, tb) and not np.array_equal(a, c)


def test_observation_has_no_image_trap(env):
    space = env.observation_space["voxels"]
    assert space.dtype == np.uint8 and len(space.shape) == 1  # never treated as an image
    v = (np.random.default_rng(0).random((5, 11, 11, 11)) < 0.4).astype(np.uint8)
    np.testing.assert_array_equal(unpack_voxels(pack_voxels(v), 11), v)
    torch_bits = unpack_bits(torch.as_tensor(pack_voxels(v)).float(), 11)[:, 0]
    np.testing.assert_array_equal(torch_bits.numpy().astype(np.uint8), v)


def test_vectorised_reward_equals_per_sample_and_success(env, rng):
    ag = rng.uniform(-10, 10, (500, 3))
    dg = ag + rng.uniform(-6, 6, (500, 3))
    batch = env.compute_reward(ag, dg, [{}] * 500)
    single = np.array([env.compute_reward(a, d, {}) for a, d in zip(ag, dg, strict=True)])
    np.testing.assert_array_equal(batch, single)
    inf = np.max(np.abs(ag - dg), axis=1)
    np.testing.assert_array_equal(batch, np.where(inf < 3.0, 0.0, -1.0))
    assert batch.dtype == np.float32


def test_episode_never_terminates_only_truncates(env):
    env.reset(seed=1)
    terminated_any = False
    for t in range(env.max_episode_steps):
        _, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        terminated_any |= terminated
        assert truncated == (t == env.max_episode_steps - 1)
        assert {"is_success", "distance", "collided"} <= info.keys()
    assert not terminated_any


def test_robot_frame_target_hand_cases():
    ag = torch.zeros(4, 3)
    dg = torch.tensor([[10.0, 0, 0], [0, 10.0, 0], [0, 0, 10.0], [100.0, 0, 0]])
    p = torch.tensor([[1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0], [0, 1.0, 0]])
    got = robot_frame_target(ag, dg, p) * TARGET_SCALE
    # p = e_x: q1 = e_z x e_x = e_y, q2 = p x q1 = e_z.
    np.testing.assert_allclose(got[0], [10, 0, 0], atol=1e-6)
    np.testing.assert_allclose(got[1], [0, 10, 0], atol=1e-6)
    np.testing.assert_allclose(got[2], [0, 0, 10], atol=1e-6)
    # p = e_y: q1 = e_z x e_y = -e_x; a far target straight along -q1 is clipped to 27.5 a.
    np.testing.assert_allclose(got[3], [0, -TARGET_CLIP, 0], atol=1e-6)


def test_robot_frame_target_matches_simulator_frame_and_follows_relabelled_goal(rng):
    p = rng.normal(size=(64, 3))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    p[0] = [0, 0, 1.0]
    q1, q2 = frames(p)
    ag = rng.uniform(-50, 50, (64, 3))
    new_goal = ag + rng.uniform(-20, 20, (64, 3))  # what HER writes into desired_goal
    got = robot_frame_target(*(torch.as_tensor(x) for x in (ag, new_goal, p))).numpy()
    rel = new_goal - ag
    want = np.stack([np.sum(rel * p, 1), np.sum(rel * q1, 1), np.sum(rel * q2, 1)], 1) / 20
    np.testing.assert_allclose(got, want, atol=1e-9)


@pytest.mark.parametrize("arch, size", [("cpu", 11), ("paper", 11), ("cpu", 30), ("paper", 30)])
def test_extractor_output_shape(arch, size):
    env = MicrobotNavEnv([Scene(FreeSpace())], sensor=microbot_rl.VoxelSensor(size, 30 / size))
    ex = VoxelTargetExtractor(env.observation_space, size, arch, vector_dim=32)
    obs = {
        k: torch.as_tensor(np.stack([env.reset(seed=i)[0][k] for i in range(3)])).float() for k in env.observation_space.spaces
    }
    out = ex(obs)
    assert out.shape == (3, ex.features_dim)
    if arch == "paper" and size == 11:
        assert ex.features_dim == 1728 + 32  # the authors' 1728 conv features
    with pytest.raises(ValueError, match=r"policy\.arch"):
        VoxelTargetExtractor(env.observation_space, size, "big")


def test_curriculum_values():
    assert curriculum_fraction(0, 0.3, 1.0, 10_000) == pytest.approx(0.3)
    assert curriculum_fraction(10_000, 0.3, 1.0, 10_000) == pytest.approx(1 - 0.7 / math.e)
    assert curriculum_fraction(1e9, 0.3, 1.0, 10_000) == pytest.approx(1.0)
    task = ReachTarget(3.0, 2.0, 40.0, curriculum_fraction=0.3)
    assert task.distance_cap == pytest.approx(12.0)
    rng = np.random.default_rng(0)
    scene = Scene(FreeSpace())
    d = [task.distance(0, task.sample_target(rng, scene, np.zeros(3))) for _ in range(300)]
    assert 2.0 <= min(d) and max(d) <= 12.0 + 1e-9
    with pytest.raises(ValueError, match=r"set_curriculum: fraction = 1\.5") as e:
        task.set_curriculum(1.5)
    assert not isinstance(e.value, ConfigError)  # a call argument, not a config key


def test_ou_noise_uses_dt_1_and_decays():
    n = DecayingOUNoise(2, theta=0.15, sigma_start=0.5, sigma_end=0.1, decay_steps=1000, seed=0)
    assert n.sigma == 0.5
    xs = np.array([n() for _ in range(1000)])
    assert n.sigma == pytest.approx(0.1)
    # Early, sigma ~ 0.5 with dt = 1: the process wanders with std ~ sigma / sqrt(2 theta) ~ 0.9
    # (SB3's default dt = 1e-2 would give ~0.09).
    assert 0.4 < xs[:300].std() < 1.5
    n.reset()
    assert np.all(n._x == 0)
