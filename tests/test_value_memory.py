"""The critic of a policy with motion memory, valued on the history the robot read in each state:
the same observation, bit for bit, as the env's and the batched controller's."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch
from hydra.utils import instantiate
from stable_baselines3.common.env_util import make_vec_env

from microbot_rl.control.learned import LearnedController
from microbot_rl.control.rollout import rollout
from microbot_rl.evaluation.value import policy_memory, start_history, state_values, trajectory_history
from microbot_rl.nav.agent import build_model
from microbot_rl.nav.env import MicrobotNavEnv
from microbot_rl.nav.policy import LoadedPolicy
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import FreeSpace
from tests.helpers import smoke_cfg

K = 3
STEPS = 25
#: An RBC of scale 2 across the x axis: robots steered at targets behind it press against it.
ONE_RBC = Scene(FreeSpace(40.0), [[-8.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], [2.0])


@pytest.fixture(scope="module", params=[0, K], ids=["no_memory", "memory"])
def policy(request, tmp_path_factory) -> LoadedPolicy:
    """An untrained smoke policy remembering ``0`` or ``K`` steps: its random weights read the
    history, so a wrong history changes its values."""
    cfg = smoke_cfg(tmp_path_factory.mktemp("smoke"), f"env.history={request.param}")
    model = build_model(cfg, make_vec_env(lambda: instantiate(cfg.env), n_envs=1))
    model.policy.set_training_mode(False)
    return LoadedPolicy(model.policy, instantiate(cfg.sensor), instantiate(cfg.physics))


def env_episode(policy: LoadedPolicy, k: int):
    """``STEPS`` steps of the env with Brownian noise, the policy acting on the env's own
    observations: those observations, the positions, the orientations and the actions."""
    env = MicrobotNavEnv([ONE_RBC], physics=dataclasses.replace(policy.physics, noise=True), sensor=policy.sensor, history=k)
    obs, _ = env.reset(seed=7)
    seen, traj, oris, actions = [], [env._sim.pos[0].copy()], [], []
    for _ in range(STEPS):
        seen.append(obs)
        oris.append(env._sim.ori[0].copy())
        action, _ = policy.predict(obs, deterministic=True)
        actions.append(action)
        obs, *_ = env.step(action)
        traj.append(env._sim.pos[0].copy())
    batch = {key: np.stack([o[key] for o in seen]) for key in seen[0]}
    return batch, np.array(traj)[:, None], np.array(oris)[:, None], np.array(actions)[:, None], env._target[0]


def critic_on(policy: LoadedPolicy, batch: dict[str, np.ndarray]) -> np.ndarray:
    """``Q(s, mu(s))`` of the first critic on observations as given."""
    model = policy.model
    actions, _ = model.predict(batch, deterministic=True)
    obs_t, _ = model.obs_to_tensor(batch)
    with torch.no_grad():
        q = model.critic(obs_t, torch.as_tensor(actions))[0]
    return q[:, 0].numpy().astype(np.float64)


def test_value_on_the_rollout_s_history_is_the_critic_on_the_env_s_observation(policy):
    k = policy_memory(policy)
    batch, traj, oris, actions, target = env_episode(policy, k)
    history = trajectory_history(policy, traj, actions, oris)
    seen = None if history is None else history[:, 0]
    v, _ = state_values(policy, ONE_RBC, traj[:-1, 0], oris[:, 0], target, seen)
    np.testing.assert_array_equal(v, critic_on(policy, batch))
    if k == 0:
        assert history is None and start_history(policy, traj[:-1, 0], oris[:, 0]) is None
        return
    np.testing.assert_array_equal(seen, batch["history"])
    # Pressed against the RBC or not, the robot moved: a state with no past reads zeros, which
    # is the env's first step only, and values the later states otherwise.
    assert not seen[0].any() and seen[1:].any(axis=1).all()
    fresh, _ = state_values(policy, ONE_RBC, traj[:-1, 0], oris[:, 0], target)
    assert fresh[0] == v[0] and np.all(fresh[1:] != v[1:])
    with pytest.raises(ValueError, match="history of shape"):
        state_values(policy, ONE_RBC, traj[:-1, 0], oris[:, 0], target, seen[:, :-1])


def test_rollout_s_history_is_what_the_batched_controller_read(policy):
    """The held-states study's path: a lockstep rollout's positions, orientations and actions
    give back, bit for bit, the history the controller's policy read at each step."""
    controller = LearnedController(policy)
    read = []
    observe = controller.observe

    def spy(pos, ori, voxels, targets):
        obs = observe(pos, ori, voxels, targets)
        read.append(obs.get("history"))
        return obs

    controller.observe = spy
    rng = np.random.default_rng(3)
    starts = np.column_stack([rng.uniform(-30, -15, 6), rng.uniform(-3, 3, 6), rng.uniform(-3, 3, 6)])
    oris, actions = [], []
    physics = dataclasses.replace(policy.physics, noise=True)
    traj = rollout(
        controller,
        ONE_RBC,
        starts,
        random_axes(rng, 6),
        physics,
        policy.sensor,
        lambda pos: np.zeros_like(pos),
        STEPS,
        seed=1,
        record_orientations=oris,
        record_actions=actions,
    )
    history = trajectory_history(policy, traj, actions, oris)
    if history is None:
        assert all(h is None for h in read)
        with pytest.raises(ValueError, match="remembers 0 steps"):
            state_values(policy, ONE_RBC, traj[0], oris[0], np.zeros(3), np.zeros((6, 5 * K), np.float32))
        return
    np.testing.assert_array_equal(history, np.stack(read))
    with pytest.raises(ValueError, match="one rollout"):
        trajectory_history(policy, traj, actions[:-1], oris)
