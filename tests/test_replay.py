"""n-step HER targets (:mod:`microbot_rl.nav.replay`): against SB3's one-step HER, against
returns summed by hand, cut at episode ends and terminations, and inside a DDPG update."""

import numpy as np
import pytest
import torch
from hydra.utils import instantiate
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.env_util import make_vec_env

from microbot_rl.errors import ConfigError
from microbot_rl.nav.replay import NStepHerReplayBuffer
from microbot_rl.nav.training import build_model
from tests.helpers import smoke_cfg

GAMMA = 0.9


def filled(tmp_path, n_steps: int, episodes: int = 3, cls=NStepHerReplayBuffer, **kw):
    """A buffer holding ``episodes`` whole free-space episodes of random actions."""
    cfg = smoke_cfg(tmp_path, "env.max_episode_steps=12")
    env = make_vec_env(lambda: instantiate(cfg.env), n_envs=1, seed=0)
    extra = {"n_steps": n_steps, "gamma": GAMMA} if cls is NStepHerReplayBuffer else {}
    buf = cls(200, env.observation_space, env.action_space, env=env, device="cpu",
              n_sampled_goal=4, **extra, **kw)  # fmt: skip
    obs = env.reset()
    rng = np.random.default_rng(0)
    done_episodes = 0
    while done_episodes < episodes:
        action = rng.uniform(-1, 1, size=(1, 2)).astype(np.float32)
        next_obs, reward, done, info = env.step(action)
        real_next = {k: v.copy() for k, v in next_obs.items()}
        if done[0]:
            for k in real_next:
                real_next[k] = info[0]["terminal_observation"][k][None]
            done_episodes += 1
        buf.add(obs, real_next, action, reward, done, info)
        obs = next_obs
    return buf, env


def by_hand(buf, env, t: int, goal: np.ndarray, n: int) -> tuple[float, int]:
    """The n-step return from stored step ``t`` and the steps it sums."""
    end = buf.ep_start[t, 0] + buf.ep_length[t, 0]
    total, m = 0.0, 0
    for k in range(n):
        if t + k >= end:
            break
        ag = buf.next_observations["achieved_goal"][t + k, 0][None]
        total += GAMMA**k * float(env.env_method("compute_reward", ag, goal[None], [{}])[0][0])
        m += 1
        if buf.dones[t + k, 0] and not buf.timeouts[t + k, 0]:
            break
    return total, m


def test_one_step_is_her_unchanged(tmp_path):
    buf, _ = filled(tmp_path, n_steps=1)
    b = np.flatnonzero(buf.ep_length[:, 0] > 0)
    e = np.zeros_like(b)
    ours = buf.n_step_samples(b, e, buf.observations["desired_goal"][b, 0])
    sb3 = HerReplayBuffer._get_real_samples(buf, b, e)
    for key in sb3.observations:
        torch.testing.assert_close(ours.observations[key], sb3.observations[key])
        torch.testing.assert_close(ours.next_observations[key], sb3.next_observations[key])
    torch.testing.assert_close(ours.rewards, sb3.rewards)
    torch.testing.assert_close(ours.dones, sb3.dones)
    torch.testing.assert_close(ours.actions, sb3.actions)
    assert torch.all(ours.discounts == np.float32(GAMMA))


@pytest.mark.parametrize("n", [3, 5])
def test_returns_are_summed_to_the_episode_end_for_any_goal(tmp_path, n):
    buf, env = filled(tmp_path, n_steps=n)
    b = np.flatnonzero(buf.ep_length[:, 0] > 0)
    e = np.zeros_like(b)
    # Goals the robot reaches within the n steps (relabelled) and the stored real ones.
    reached = buf.next_observations["achieved_goal"][np.minimum(b + 1, b.max()), 0]
    for goals in (buf.observations["desired_goal"][b, 0], reached):
        s = buf.n_step_samples(b, e, goals)
        expected = [by_hand(buf, env, t, g, n) for t, g in zip(b, goals, strict=True)]
        np.testing.assert_allclose(s.rewards.numpy()[:, 0], [r for r, _ in expected], rtol=1e-6)
        m = np.array([m for _, m in expected])
        np.testing.assert_allclose(s.discounts.numpy()[:, 0], GAMMA**m, rtol=1e-6)
        last = b + m - 1
        np.testing.assert_array_equal(
            s.next_observations["observation"].numpy(),
            buf.next_observations["observation"][last, 0],
        )
        np.testing.assert_array_equal(s.next_observations["desired_goal"].numpy(), goals)
        assert m.min() >= 1 and m.max() == n and (m < n).any()  # episode ends cut some
    # Some reached goals give returns above the -sum of discounts: the reward is real.
    assert (s.rewards.numpy()[:, 0] > -(1 - GAMMA**n) / (1 - GAMMA) + 1e-6).any()


def test_a_true_termination_ends_the_sum_and_the_bootstrap(tmp_path):
    buf, _ = filled(tmp_path, n_steps=4)
    buf.dones[2, 0] = 1.0  # as if the episode had terminated at step 2
    b = np.array([0, 1, 2])
    s = buf.n_step_samples(b, np.zeros(3, dtype=int), buf.observations["desired_goal"][b, 0])
    np.testing.assert_allclose(s.discounts.numpy()[:, 0], GAMMA ** np.array([3, 2, 1]), rtol=1e-6)
    assert s.dones.numpy()[:, 0].tolist() == [1.0, 1.0, 1.0]


def test_sample_relabels_the_her_share_and_ddpg_trains_on_it(tmp_path):
    buf, _ = filled(tmp_path, n_steps=3)
    s = buf.sample(64)
    assert s.discounts.shape == (64, 1) and s.rewards.shape == (64, 1)
    cfg = smoke_cfg(
        tmp_path, "algo.her.n_steps=3", "algo.learning_starts=30", "env.max_episode_steps=12"
    )
    env = make_vec_env(lambda: instantiate(cfg.env), n_envs=1, seed=0)
    model = build_model(cfg, env)
    assert isinstance(model.replay_buffer, NStepHerReplayBuffer)
    assert model.replay_buffer.n_steps == 3 and model.replay_buffer.gamma == cfg.algo.gamma
    before = [p.clone() for p in model.critic.parameters()]
    model.learn(150)
    after = model.critic.parameters()
    assert any(not torch.equal(a, p) for a, p in zip(before, after, strict=True))


def test_n_steps_out_of_range_names_the_key(tmp_path):
    with pytest.raises(ConfigError, match=r"algo\.her\.n_steps"):
        filled(tmp_path, n_steps=0, episodes=1)
