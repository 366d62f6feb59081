"""The asymmetric critic (``env.critic_sensor``): the critic alone reads a second, larger cube;
the actor acts the same whatever that cube holds (so a deployed policy needs none), HER's
relabelled samples keep the cube of their own state, a critic widened from a parent without the
cube values states exactly as the parent did, and a trained policy loads from its safe files
with the critic's sensor and acts as it did."""

import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env
from hydra.utils import instantiate
from omegaconf import OmegaConf
from stable_baselines3.common.env_util import make_vec_env

from microbot_rl.errors import ConfigError
from microbot_rl.evaluation.value import state_values
from microbot_rl.nav.agent import build_model, widened_state
from microbot_rl.nav.config_checks import check_training_config
from microbot_rl.nav.observation import unpack_voxels
from microbot_rl.nav.policy import load_policy, save_weights
from microbot_rl.nav.registration import vessel_env
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import StraightVessel
from microbot_rl.world.voxel_sensor import VoxelSensor
from tests.helpers import her_buffer, smoke_cfg

CRITIC = "env.critic_sensor={_target_: microbot_rl.world.voxel_sensor.VoxelSensor, size: 15, voxel_width: 2.5}"
#: A tube narrower than the critic's cube, so the cube reads wall and RBCs.
WORLD = WorldSpec(StraightVessel(12.0, 60.0), 0.1, 3)


def _env(**kwargs):
    return vessel_env([WORLD], critic_sensor=VoxelSensor(15, 2.5), max_episode_steps=10, **kwargs)


def test_env_observes_the_critic_cube_of_the_robot_s_state():
    env = _env()
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    sim = env._sim
    cube = env.critic_sensor.sense(sim.scene.arrays, sim.pos, sim.ori)
    np.testing.assert_array_equal(unpack_voxels(obs["critic_voxels"][None], 15), cube)
    assert 0 < cube.mean() < 1  # wall and lumen both in view


def test_her_samples_keep_the_critic_cube_of_their_own_state():
    """HER relabels the goal only: a sampled observation's critic cube is the one stored with
    its own position and orientation, relabelled or not."""
    env = make_vec_env(_env, n_envs=1, seed=0)
    buf = her_buffer(env, 200, 40)
    s = buf.sample(128)
    stored = {k: buf.observations[k][:40, 0] for k in ("achieved_goal", "observation", "critic_voxels")}
    sampled = {k: s.observations[k].numpy() for k in ("achieved_goal", "observation", "critic_voxels", "desired_goal")}
    for i in range(128):
        row = np.flatnonzero(
            np.all(stored["achieved_goal"] == sampled["achieved_goal"][i], axis=1)
            & np.all(stored["observation"] == sampled["observation"][i], axis=1)
        )
        assert len(row) == 1
        np.testing.assert_array_equal(stored["critic_voxels"][row[0]], sampled["critic_voxels"][i])
    relabelled = ~np.any(np.all(sampled["desired_goal"][:, None] == buf.observations["desired_goal"][:40, 0][None], -1), 1)
    assert relabelled.any()


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """A smoke agent without the critic cube (the parent) and one with it, widened from it."""
    tmp = tmp_path_factory.mktemp("asym")
    parent_cfg, child_cfg = smoke_cfg(tmp), smoke_cfg(tmp, CRITIC)
    parent = build_model(parent_cfg, make_vec_env(lambda: instantiate(parent_cfg.env), n_envs=1))
    child = build_model(child_cfg, make_vec_env(lambda: instantiate(child_cfg.env), n_envs=1))
    child.policy.load_state_dict(widened_state(child.policy.state_dict(), parent.policy.state_dict()))
    return parent, child, child_cfg


def _batch(n: int = 8) -> dict[str, np.ndarray]:
    env = _env()
    obs = [env.reset(seed=s)[0] for s in range(n)]
    return {k: np.stack([o[k] for o in obs]) for k in obs[0]}


def test_only_the_critic_reads_the_critic_cube(models):
    _, child, _ = models
    assert not any("privileged" in k for k, _ in child.actor.named_parameters())
    assert any("privileged" in k for k, _ in child.critic.named_parameters())
    batch = _batch()
    full = dict(batch, critic_voxels=np.full_like(batch["critic_voxels"], 255))
    deployed = {k: v for k, v in batch.items() if k != "critic_voxels"}
    action = child.policy.predict(batch, deterministic=True)[0]
    np.testing.assert_array_equal(action, child.policy.predict(full, deterministic=True)[0])
    np.testing.assert_array_equal(action, child.policy.predict(deployed, deterministic=True)[0])


def test_widened_critic_values_states_as_its_parent_then_learns_from_the_cube(models):
    parent, child, _ = models
    batch = _batch()
    plain = {k: v for k, v in batch.items() if k != "critic_voxels"}
    a = torch.zeros(len(batch["voxels"]), 2)
    with torch.no_grad():
        q_child = child.critic(child.policy.obs_to_tensor(batch)[0], a)[0]
        q_parent = parent.critic(parent.policy.obs_to_tensor(plain)[0], a)[0]
    torch.testing.assert_close(q_child, q_parent)
    readout = child.critic.features_extractor.privileged[-1].weight
    assert not readout.any()
    child.learn(150)  # the smoke config learns from step 100
    assert readout.abs().sum() > 0  # the critic's loss moved its reading of the cube
    assert child.critic_target.features_extractor.privileged[-1].weight.abs().sum() > 0  # Polyak-averaged in


def test_trained_policy_loads_with_its_critic_sensor_and_acts_as_trained(models, tmp_path):
    _, child, cfg = models
    save_weights(child.policy, tmp_path / "policy.safetensors", "ddpg")
    (tmp_path / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.to_container(cfg, resolve=True)))
    loaded = load_policy(tmp_path, device="cpu")
    assert (loaded.critic_sensor.size, loaded.critic_sensor.voxel_width) == (15, 2.5)
    batch = _batch()
    deployed = {k: v for k, v in batch.items() if k != "critic_voxels"}
    child.policy.set_training_mode(False)
    np.testing.assert_array_equal(loaded.predict(deployed)[0], child.policy.predict(deployed, deterministic=True)[0])
    env = _env()
    env.reset(seed=0)
    sim = env._sim
    values, _ = state_values(loaded, sim.scene, sim.pos, sim.ori, env._target[0])
    with torch.no_grad():
        obs_t = child.policy.obs_to_tensor({k: v[None] for k, v in env._obs().items()})[0]
        q = child.critic(obs_t, child.actor(obs_t))[0][0, 0].item()
    assert values[0] == pytest.approx(q, rel=1e-5)


@pytest.mark.parametrize(
    ("override", "key"),
    [("algo=sac_her", "env.critic_sensor"), ("policy.share_features_extractor=true", "policy.share_features_extractor")],
)
def test_asymmetric_critic_refuses_what_it_cannot_build(tmp_path, override, key):
    with pytest.raises(ConfigError, match=key):
        check_training_config(smoke_cfg(tmp_path, CRITIC, override))
