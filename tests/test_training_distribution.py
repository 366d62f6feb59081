"""The training distributions of issue 8: Algorithm-1 path targets, targets behind RBCs, the
density curriculum; and the critic-guided action choice."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from microbot_rl import ConfigError, Scene, StraightVessel
from microbot_rl.control.learned import CriticSearchController, LearnedController
from microbot_rl.nav.callbacks import CurriculumCallback
from microbot_rl.nav.env import MicrobotNavEnv
from microbot_rl.nav.task import ReachTarget, segment_blocked
from microbot_rl.world.paths import point_ahead, random_path_through
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import CurvedVessel, FreeSpace


def _free_start(scene: Scene, rng: np.random.Generator) -> np.ndarray:
    while True:
        cand = scene.vessel.sample_inside(rng, 16, 1.0)
        free = cand[~scene.blocked(cand)]
        if len(free):
            return free[0]


@pytest.mark.parametrize("vessel", [StraightVessel(50.0, 100.0), StraightVessel(12.0, 200.0), CurvedVessel(15.0)])
def test_random_paths_start_at_the_point_stay_in_the_lumen_and_run_along_the_axis(vessel, rng):
    helices = 0
    for _ in range(40):
        p = vessel.sample_inside(rng, 1, 1.0)[0]
        path = random_path_through(vessel, p, rng, length=40.0)
        pts = path.points
        assert np.allclose(pts[0], p)
        assert not vessel.outside(pts, 0.0).any()
        # Steps near the 0.25 a spacing, and monotone in z (up or down the vessel).
        steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        assert steps.max() < 0.5
        dz = np.diff(pts[:, 2])
        assert (dz >= 0).all() or (dz <= 0).all()
        lateral = (
            np.hypot(*(pts[:, :2] - vessel.centreline(pts[:, 2])[:, :2]).T)
            if isinstance(vessel, CurvedVessel)
            else np.hypot(pts[:, 0], pts[:, 1])
        )
        # Axial paths keep their distance from the axis (scaled with the lumen), helices too;
        # a helix turns about the axis.
        r0 = lateral[0] / (vessel.radius_at(p[2]) if isinstance(vessel, CurvedVessel) else 1.0)
        scale = vessel.radius_at(pts[:, 2]) if isinstance(vessel, CurvedVessel) else 1.0
        assert np.allclose(lateral, r0 * scale, atol=1e-6)
        centre = vessel.centreline(pts[:, 2]) if isinstance(vessel, CurvedVessel) else 0 * pts
        phase = np.unwrap(np.arctan2(*(pts - centre)[:, 1::-1].T))
        helices += abs(phase[-1] - phase[0]) > 0.5
    assert 5 <= helices <= 35


def test_free_space_paths_are_straight_lines(rng):
    directions = []
    for _ in range(20):
        path = random_path_through(FreeSpace(100.0), np.zeros(3), rng, length=30.0)
        u = path.points[-1] / np.linalg.norm(path.points[-1])
        assert np.allclose(np.cross(path.points[1:], u), 0.0, atol=1e-9)
        assert path.q_end == pytest.approx(30.0, abs=0.3)
        directions.append(u)
    assert np.linalg.norm(np.mean(directions, axis=0)) < 0.6  # random directions


def test_point_ahead_is_algorithm_1s_target():
    samples = np.stack([np.zeros(11), np.zeros(11), np.arange(11.0)], 1)
    assert np.allclose(point_ahead(samples, np.array([0.0, 0.0, 2.0]), 3.5), [0, 0, 6])
    # the first sample at least d_s away, even one behind the robot; the end if none is
    assert np.allclose(point_ahead(samples, np.array([0.0, 0.0, 9.0]), 5.0), [0, 0, 0])
    assert np.allclose(point_ahead(samples, np.array([0.0, 0.0, 0.0]), 50.0), [0, 0, 10])


def test_path_targets_lie_d_s_ahead_on_free_points(r25_scene, rng):
    task = ReachTarget(3.0, 2.0, 40.0, path_fraction=1.0, lookahead=(13.0, 20.0))
    ahead = []
    for _ in range(60):
        s = _free_start(r25_scene, rng)
        t = task.sample_target(rng, r25_scene, s)
        assert not r25_scene.blocked(t[None])[0]
        ahead.append(13.0 - 0.3 <= np.linalg.norm(t - s) <= 20.3)
    # d_s in [13, 20] a, unless the path met the vessel's end first or no free point was found
    assert np.mean(ahead) > 0.8


def test_blocked_targets_lie_behind_rbcs(r25_scene, rng):
    def blocked_share(task: ReachTarget) -> float:
        hits = []
        for _ in range(100):
            s = _free_start(r25_scene, rng)
            hits.append(segment_blocked(r25_scene, s, task.sample_target(rng, r25_scene, s)))
        return float(np.mean(hits))

    assert blocked_share(ReachTarget(3.0, 2.0, 30.0, blocked_fraction=1.0)) > 0.95
    assert blocked_share(ReachTarget(3.0, 2.0, 30.0)) < 0.8


def test_segment_blocked_hand_case():
    scene = Scene(StraightVessel(10.0, 100.0))
    assert not segment_blocked(scene, np.array([0.0, 0.0, 10.0]), np.array([0.0, 0.0, 40.0]))
    assert segment_blocked(scene, np.array([0.0, 0.0, 10.0]), np.array([0.0, 30.0, 10.0]))


def test_without_the_new_shares_targets_and_maps_are_drawn_as_before(r25_scene):
    start = np.array([0.0, 0.0, 50.0])
    task = ReachTarget(3.0, 2.0, 30.0)
    a = task.sample_target(np.random.default_rng(5), r25_scene, start)
    b = task._uniform_target(np.random.default_rng(5), r25_scene, start)  # the old draw
    assert np.array_equal(a, b)
    env = _density_env()
    draws = [env.reset(seed=i)[1]["scene"] for i in range(50)]
    env.set_density_cap(1.0)  # every map eligible: the configured weights, the same draws
    assert [env.reset(seed=i)[1]["scene"] for i in range(50)] == draws


def test_task_refuses_bad_target_shares():
    with pytest.raises(ConfigError, match=r"env\.task\.path_fraction"):
        ReachTarget(path_fraction=1.5)
    with pytest.raises(ConfigError, match=r"env\.task\.blocked_fraction.*\[0, 0\.4\]"):
        ReachTarget(path_fraction=0.6, blocked_fraction=0.5)
    with pytest.raises(ConfigError, match=r"env\.task\.lookahead"):
        ReachTarget(lookahead=(20.0, 10.0))
    with pytest.raises(ConfigError, match=r"env\.task\.lookahead"):
        ReachTarget(lookahead=(20.0,))


def _density_env() -> MicrobotNavEnv:
    vessel = StraightVessel(20.0, 40.0)
    scenes = [Scene(vessel, spec=WorldSpec(vessel, f, 0)) for f in (0.0, 0.05, 0.10, 0.14)]
    return MicrobotNavEnv(scenes, weights=[1, 1, 1, 2], max_episode_steps=5)


def test_density_cap_draws_only_maps_at_or_below_it():
    env = _density_env()
    env.set_density_cap(0.10)
    drawn = {env.reset(seed=i)[1]["scene"] for i in range(60)}
    assert drawn == {0, 1, 2}
    env.set_density_cap(0.2)
    counts = np.bincount([env.reset(seed=i)[1]["scene"] for i in range(400)], minlength=4)
    assert counts[3] > counts[0] * 1.4  # the configured weights still hold
    env.set_density_cap(-1.0)  # below every map: the sparsest
    assert {env.reset(seed=i)[1]["scene"] for i in range(20)} == {0}


def test_density_curriculum_grows_the_cap_and_checks_its_keys():
    cb = CurriculumCallback(0.5, 1.0, 100.0, density_start=0.08, density_end=0.15, density_t_d=400.0)
    caps = []
    for k in (0, 135, 340, 800, 5000):
        cb.episodes = k
        caps.append(cb.density_cap)
    assert caps[0] == pytest.approx(0.08) and np.all(np.diff(caps) > 0)
    assert caps[1] >= 0.10 and caps[2] >= 0.12
    assert 0.10 > CurriculumCallback(density_start=0.08, density_end=0.15).density_cap
    assert caps[3] >= 0.14 and caps[4] == pytest.approx(0.15, abs=1e-5)
    assert CurriculumCallback().density_cap is None
    with pytest.raises(ConfigError, match=r"curriculum\.density_start"):
        CurriculumCallback(density_start=0.5)


def test_curriculum_callback_sets_the_density_cap_on_the_envs():
    from types import SimpleNamespace

    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([_density_env])
    cb = CurriculumCallback(density_start=0.06, density_end=0.15, density_t_d=100.0)
    model = SimpleNamespace(get_env=lambda: venv, logger=configure(None, []), num_timesteps=0)
    cb.init_callback(model)
    cb.on_training_start({}, {})
    env = venv.envs[0]
    assert {env.reset(seed=i)[1]["scene"] for i in range(40)} == {0, 1}
    cb.update_locals({"dones": np.array([True])})
    cb.episodes = 10_000 - 1  # one more finished episode: the cap is ~0.15
    cb.on_step()
    assert {env.reset(seed=i)[1]["scene"] for i in range(80)} == {0, 1, 2, 3}


def test_critic_search_maximises_the_critic_and_keeps_the_actor_within_margin(smoke_policy_dir, r25_scene, rng):
    from microbot_rl.nav.observation import build_observation
    from microbot_rl.nav.policy import load_policy

    policy = load_policy(smoke_policy_dir, "cpu")
    n = 16
    pos = np.stack([_free_start(r25_scene, rng) for _ in range(n)])
    ori = random_axes(rng, n)
    targets = pos + rng.uniform(-15, 15, (n, 3))
    vox = policy.sensor.sense(r25_scene.arrays, pos, ori)
    plain = LearnedController(policy).act(pos, ori, vox, targets)
    search = CriticSearchController(policy, grid=5)
    chosen = search.act(pos, ori, vox, targets)
    model = policy.model
    obs, _ = model.obs_to_tensor(build_observation(pos, ori, vox, targets))

    def q(actions):
        with torch.no_grad():
            a = torch.as_tensor(actions, dtype=torch.float32)
            return model.critic(obs, a)[0].numpy().ravel()

    lattice = np.stack(np.meshgrid(*[np.linspace(-1, 1, 5)] * 2, indexing="ij"), -1)
    best_lattice = np.max([q(np.repeat(a[None], n, 0)) for a in lattice.reshape(-1, 2)], 0)
    assert np.all(q(chosen) >= np.maximum(q(plain), best_lattice) - 1e-4)
    # a margin no candidate clears keeps the actor's own action
    assert np.allclose(CriticSearchController(policy, 5, margin=1e9).act(pos, ori, vox, targets), plain, atol=1e-6)
    assert np.array_equal(search.act(pos, ori, vox, targets), chosen)  # deterministic
