"""n-step HER targets (:mod:`microbot_rl.nav.replay`): against SB3's one-step HER, against
returns summed by hand, cut at episode ends and terminations, and inside a DDPG update."""

import pickle

import numpy as np
import pytest
import torch
from hydra.utils import instantiate
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.utils import set_random_seed

from microbot_rl.errors import CheckpointError, ConfigError
from microbot_rl.nav.agent import build_model
from microbot_rl.nav.replay import NStepHerReplayBuffer
from microbot_rl.nav.training import train
from tests.helpers import smoke_cfg

GAMMA = 0.9


def filled(tmp_path, n_steps: int, episodes: int = 3, cls=NStepHerReplayBuffer, size: int = 200, **kw):
    """A buffer of ``size`` slots that took ``episodes`` free-space episodes of 12 random
    actions (the oldest overwritten when they do not fit)."""
    cfg = smoke_cfg(tmp_path, "env.max_episode_steps=12")
    env = make_vec_env(lambda: instantiate(cfg.env), n_envs=1, seed=0)
    extra = {"n_steps": n_steps, "gamma": GAMMA} if cls is NStepHerReplayBuffer else {}
    buf = cls(size, env.observation_space, env.action_space, env=env, device="cpu", n_sampled_goal=4, **extra, **kw)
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
    """The n-step return from stored step ``t`` and the steps it sums, step by step around
    the circular buffer."""
    size = buf.buffer_size
    left = (buf.ep_start[t, 0] + buf.ep_length[t, 0] - t) % size or size
    total, m = 0.0, 0
    for k in range(min(n, left)):
        i = (t + k) % size
        ag = buf.next_observations["achieved_goal"][i, 0][None]
        total += GAMMA**k * float(env.env_method("compute_reward", ag, goal[None], [{}])[0][0])
        m += 1
        if buf.dones[i, 0] and not buf.timeouts[i, 0]:
            break
    return total, m


def check_against_by_hand(buf, env, b: np.ndarray, goals: np.ndarray, n: int) -> np.ndarray:
    """``n_step_samples`` at ``b`` against :func:`by_hand`; the steps summed."""
    s = buf.n_step_samples(b, np.zeros_like(b), goals)
    expected = [by_hand(buf, env, t, g, n) for t, g in zip(b, goals, strict=True)]
    np.testing.assert_allclose(s.rewards.numpy()[:, 0], [r for r, _ in expected], rtol=1e-6)
    m = np.array([m for _, m in expected])
    np.testing.assert_allclose(s.discounts.numpy()[:, 0], GAMMA**m, rtol=1e-6)
    last = (b + m - 1) % buf.buffer_size
    np.testing.assert_array_equal(s.next_observations["observation"].numpy(), buf.next_observations["observation"][last, 0])
    np.testing.assert_array_equal(s.next_observations["desired_goal"].numpy(), goals)
    return m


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
        m = check_against_by_hand(buf, env, b, goals, n)
        assert m.min() >= 1 and m.max() == n and (m < n).any()  # episode ends cut some
    # Some reached goals give returns above the -sum of discounts: the reward is real.
    s = buf.n_step_samples(b, e, reached)
    assert (s.rewards.numpy()[:, 0] > -(1 - GAMMA**n) / (1 - GAMMA) + 1e-6).any()


def test_copied_infos_reach_compute_reward(tmp_path):
    buf, env = filled(tmp_path, n_steps=3, copy_info_dict=True)
    b = np.flatnonzero(buf.ep_length[:, 0] > 0)
    assert buf.infos[b[0], 0]  # the env's info dicts were kept
    check_against_by_hand(buf, env, b, buf.observations["desired_goal"][b, 0], 3)


def test_returns_are_summed_across_the_circular_buffers_end(tmp_path):
    # 3 episodes of 12 steps in 30 slots: the third fills 24..29 and 0..5, the first is gone.
    buf, env = filled(tmp_path, n_steps=5, size=30)
    b = np.flatnonzero(buf.ep_length[:, 0] > 0)
    assert buf.full and buf.ep_start[0, 0] == 24 and buf.ep_length[0, 0] == 12
    assert len(b) == 24  # the overwritten first episode is never sampled
    m = check_against_by_hand(buf, env, b, buf.observations["desired_goal"][b, 0], 5)
    wraps = buf.ep_start[b, 0] + buf.ep_length[b, 0] > 30
    assert wraps.any() and (m[wraps] == 5).any()


def test_a_true_termination_ends_the_sum_and_the_bootstrap(tmp_path):
    buf, _ = filled(tmp_path, n_steps=4)
    buf.dones[2, 0] = 1.0  # as if the episode had terminated at step 2
    b = np.array([0, 1, 2])
    s = buf.n_step_samples(b, np.zeros(3, dtype=int), buf.observations["desired_goal"][b, 0])
    np.testing.assert_allclose(s.discounts.numpy()[:, 0], GAMMA ** np.array([3, 2, 1]), rtol=1e-6)
    assert s.dones.numpy()[:, 0].tolist() == [1.0, 1.0, 1.0]


def test_sample_relabels_the_her_share_with_future_goals(tmp_path):
    buf, _ = filled(tmp_path, n_steps=3, episodes=5)
    set_random_seed(3)  # the global generator, which HerReplayBuffer draws from
    s = buf.sample(64)
    assert s.discounts.shape == (64, 1) and s.rewards.shape == (64, 1)
    # The same draws by hand: which transitions, then HER's future goals for the first 4 in 5.
    set_random_seed(3)  # the global generator, which HerReplayBuffer draws from
    valid = np.flatnonzero(buf.ep_length > 0)
    b, e = np.unravel_index(np.random.choice(valid, size=64), buf.ep_length.shape)  # noqa: NPY002
    n_virtual = int(buf.her_ratio * 64)
    assert n_virtual == 51
    future = buf._sample_goals(b[:n_virtual], e[:n_virtual])
    goals = s.observations["desired_goal"].numpy()
    np.testing.assert_array_equal(goals[:n_virtual], future)
    np.testing.assert_array_equal(goals[n_virtual:], buf.observations["desired_goal"][b, e][n_virtual:])
    for t, g in zip(b[:n_virtual], goals[:n_virtual], strict=True):
        end = buf.ep_start[t, 0] + buf.ep_length[t, 0]
        assert any(np.array_equal(g, buf.next_observations["achieved_goal"][i, 0]) for i in range(t, end))
    torch.testing.assert_close(s.rewards, buf.n_step_samples(b, e, goals).rewards)


def test_the_buffer_pickles_with_its_targets_and_a_resume_must_match_them(tmp_path, smoke_training):
    buf, env = filled(tmp_path, n_steps=4)
    back = pickle.loads(pickle.dumps(buf))
    assert (back.n_steps, back.gamma) == (4, GAMMA)
    back.set_env(env)
    b, e = np.arange(5), np.zeros(5, dtype=int)
    goals = buf.observations["desired_goal"][:5, 0]
    torch.testing.assert_close(back.n_step_samples(b, e, goals).rewards, buf.n_step_samples(b, e, goals).rewards)
    ckpt = smoke_training.run / "checkpoint"
    with pytest.raises(CheckpointError, match=r"algo\.her\.n_steps = 3"):
        train(smoke_cfg(tmp_path, f"resume={ckpt}", "algo.her.n_steps=3"), tmp_path / "run")
    with pytest.raises(CheckpointError, match=r"algo\.her\.held_share = 0\.3"):
        train(smoke_cfg(tmp_path, f"resume={ckpt}", "algo.her.held_share=0.3"), tmp_path / "r2")


def test_ddpg_trains_on_n_step_targets(tmp_path):
    cfg = smoke_cfg(tmp_path, "algo.her.n_steps=3", "algo.learning_starts=30", "env.max_episode_steps=12")
    env = make_vec_env(lambda: instantiate(cfg.env), n_envs=1, seed=0)
    model = build_model(cfg, env)
    assert isinstance(model.replay_buffer, NStepHerReplayBuffer)
    assert model.replay_buffer.n_steps == 3 and model.replay_buffer.gamma == cfg.algo.gamma
    before = [p.clone() for p in model.critic.parameters()]
    model.learn(150)
    after = model.critic.parameters()
    assert any(not torch.equal(a, p) for a, p in zip(before, after, strict=True))


def test_n_steps_out_of_range_or_without_gamma_names_the_key(tmp_path):
    with pytest.raises(ConfigError, match=r"algo\.her\.n_steps"):
        filled(tmp_path, n_steps=0, episodes=1)
    cfg = smoke_cfg(tmp_path)
    env = make_vec_env(lambda: instantiate(cfg.env), n_envs=1)
    with pytest.raises(ConfigError, match=r"algo\.gamma"):
        NStepHerReplayBuffer(10, env.observation_space, env.action_space, env=env, n_steps=2)


def test_held_transitions_are_marked_and_drawn_at_their_share(tmp_path):
    buf, _ = filled(tmp_path, n_steps=1, episodes=4, held_share=0.5)
    assert not buf.held.any()  # free space: every step moves 2 a
    obs = {k: v[0:1, 0].copy() for k, v in buf.observations.items()}
    pos = buf.pos
    buf.add(obs, obs, buf.actions[0:1, 0], buf.rewards[0:1, 0], np.array([False]), [{}])
    assert buf.held[pos, 0]  # a step that went nowhere
    buf.held[:] = False
    marked = np.flatnonzero(buf.ep_length[:, 0] > 0)[::6]
    buf.held[marked, 0] = True
    set_random_seed(0)
    s = buf.sample(400)
    drawn = s.observations["observation"].numpy()
    from_marked = (drawn[:, None, :] == buf.observations["observation"][marked, 0][None]).all(-1)
    # half from the marked, plus the uniform half's own share of them
    share = len(marked) / (buf.ep_length[:, 0] > 0).sum()
    assert from_marked.any(axis=1).mean() == pytest.approx(0.5 + 0.5 * share, abs=0.06)
    with pytest.raises(ConfigError, match=r"algo\.her\.held_share"):
        filled(tmp_path, n_steps=1, episodes=1, held_share=1.5)
