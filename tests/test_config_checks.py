"""A bad training config is refused before any work starts, naming its dotted key."""

import pytest

import microbot_rl.nav.registration as registration
import microbot_rl.nav.training as training
from microbot_rl.errors import ConfigError, check_int
from microbot_rl.nav.algorithms import ALGORITHMS
from microbot_rl.nav.config_checks import ALGO_KEYS, check_training_config
from tests.test_training import smoke_cfg

BAD = [
    # algo: each of these trained silently or died inside SB3 before
    ("algo.gamma=1.5", "algo.gamma"),
    ("algo.gamma=-0.1", "algo.gamma"),
    ("algo.tau=2", "algo.tau"),
    ("algo.tau=0", "algo.tau"),
    ("algo.batch_size=0", "algo.batch_size"),
    ("algo.batch_size=1.5", "algo.batch_size"),
    ("algo.buffer_size=0", "algo.buffer_size"),
    ("algo.buffer_size=1.0e5", "algo.buffer_size"),  # a float would crash numpy later
    ("algo.train_freq=0", "algo.train_freq"),
    ("algo.train_freq=[2,fortnight]", "algo.train_freq"),
    ("algo.gradient_steps=0", "algo.gradient_steps"),
    ("algo.learning_starts=-1", "algo.learning_starts"),
    ("algo.learning_rate=0", "algo.learning_rate"),
    ("algo.learning_rate=abc", "algo.learning_rate"),
    ("algo.name=ppo", "algo.name"),
    ("+algo.gamme=0.9", "algo.gamme"),  # a typo is not passed on to SB3
    ("+algo.seed=3", "algo.seed"),  # set by training (seed), not by algo
    ("+algo.policy_delay=2", "algo.policy_delay"),  # TD3's, not DDPG's
    ("+algo.optimize_memory_usage=true", "algo.optimize_memory_usage"),  # HER cannot
    ("algo.her.n_sampled_goal=-1", "algo.her.n_sampled_goal"),
    ("algo.her.goal_selection_strategy=best", "algo.her.goal_selection_strategy"),
    ("algo.her.n_steps=0", "algo.her.n_steps"),
    ("+algo.her.n_goals=2", "algo.her.n_goals"),
    ("algo.noise.theta=-1", "algo.noise.theta"),
    ("algo.noise.decay_steps=0", "algo.noise.decay_steps"),
    ("algo.noise.dt=0", "algo.noise.dt"),
    ("+algo.noise.mu=0", "algo.noise.mu"),
    ("~algo.noise._target_", "algo.noise"),
    # per algorithm
    ("algo=td3_her algo.policy_delay=0", "algo.policy_delay"),
    ("algo=td3_her algo.target_policy_noise=-0.2", "algo.target_policy_noise"),
    ("algo=sac_her algo.ent_coef=-1", "algo.ent_coef"),
    ("algo=sac_her algo.ent_coef=auto_x", "algo.ent_coef"),
    ("algo=sac_her +algo.policy_delay=2", "algo.policy_delay"),
    ("algo=sac_her experiment=vessels_finetune", "algo.noise"),  # ignored by SAC: refused
    # policy
    ("policy.arch=foo", "policy.arch"),
    ("policy.vector_dim=0", "policy.vector_dim"),
    ("policy.net_arch=[64,0]", "policy.net_arch"),
    ("policy.net_arch=64", "policy.net_arch"),
    ("policy.share_features_extractor=maybe", "policy.share_features_extractor"),
    ("+policy.activation=relu", "policy.activation"),
    ("~policy.arch", "policy.arch"),
    # callbacks
    ("callbacks.checkpoint.save_freq=0", "callbacks.checkpoint.save_freq"),
    ("callbacks.eval.eval_freq=0", "callbacks.eval.eval_freq"),
    ("+callbacks.eval.every=5", "callbacks.eval.every"),
    ("callbacks.eval.evaluator.n_episodes=0", "callbacks.eval.evaluator.n_episodes"),
    ("callbacks.eval.evaluator.max_steps=0", "callbacks.eval.evaluator.max_steps"),
    ("callbacks.eval.evaluator.distance=[30.0,10.0]", "callbacks.eval.evaluator.distance"),
    ("callbacks.eval.evaluator.arrival_threshold=0", "callbacks.eval.evaluator.arrival_threshold"),
    ("callbacks.eval.evaluator.worlds.free=null", "callbacks.eval.evaluator.worlds"),
    ("+callbacks.eval.evaluator.episodes=5", "callbacks.eval.evaluator.episodes"),
    # the top level, the curriculum, and the parts that check themselves
    ("total_timesteps=0", "total_timesteps"),
    ("n_envs=0", "n_envs"),
    ("threads=0", "threads"),
    ("seed=-1", "seed"),
    ("device=gpu", "device"),
    ("curriculum.t_s=1.5", "curriculum.t_s"),
    ("+curriculum.k=3", "curriculum.k"),
    ("env.max_episode_steps=0", "env.max_episode_steps"),
    ("env.task.arrival_threshold=0", "env.task.arrival_threshold"),
    ("physics.v_sp=-1", "physics.v_sp"),
    ("sensor.size=0", "sensor.size"),
]


@pytest.fixture
def no_work(monkeypatch):
    """Building an environment fails the test: a config error must come first."""

    def built(*args, **kwargs):
        raise AssertionError("an environment was built before the config was checked")

    for module, name in ((training, "make_vec_env"), (registration, "vessel_env"), (registration, "freespace_env")):
        monkeypatch.setattr(module, name, built)


@pytest.mark.parametrize("overrides, field", BAD, ids=[o for o, _ in BAD])
def test_bad_value_is_refused_before_any_work(tmp_path, no_work, overrides, field):
    cfg = smoke_cfg(tmp_path, *overrides.split())
    run = tmp_path / "run"
    with pytest.raises(ConfigError) as e:
        training.train(cfg, run)
    assert e.value.field == field
    assert e.value.allowed and "allowed" in str(e.value)
    assert not run.exists()  # nothing written either


@pytest.mark.parametrize(
    "overrides",
    [
        (f"experiment={exp}", f"algo={algo}", f"policy={policy}")
        for exp in ("smoke", "freespace", "vessels", "vessels_finetune", "vessels_robust_td3")
        for algo in ("ddpg_her", "td3_her", "sac_her")
        for policy in ("cpu", "paper")
        if not (algo == "sac_her" and exp in ("vessels_finetune", "vessels_robust_td3"))
    ],
)
def test_shipped_configs_pass(tmp_path, overrides):
    check_training_config(smoke_cfg(tmp_path, *overrides))


@pytest.mark.parametrize(
    "overrides",
    [
        ("algo.train_freq=[1,episode]",),
        ("algo.gradient_steps=-1", "algo.her.n_sampled_goal=0"),
        ("algo=sac_her", "algo.ent_coef=auto_0.1", "+algo.target_entropy=-2.0"),
        ("algo=td3_her", "+algo.stats_window_size=50"),
        ("policy.net_arch=[]", "device=cuda:1", "algo.gamma=0", "algo.tau=1"),
        ("algo.noise=null",),
    ],
)
def test_edge_values_that_sb3_accepts_pass(tmp_path, overrides):
    check_training_config(smoke_cfg(tmp_path, *overrides))


def test_every_algorithm_has_a_schema():
    assert set(ALGO_KEYS) == set(ALGORITHMS)


def test_an_empty_map_list_names_env_maps():
    with pytest.raises(ConfigError) as e:
        registration.vessel_env(maps=[])
    assert e.value.field == "env.maps"


@pytest.mark.parametrize("value", ["two", None, [1], True, 1.5])
def test_check_int_refuses_what_is_not_an_integer(value):
    with pytest.raises(ConfigError) as e:
        check_int("n_envs", value, 1)
    assert e.value.field == "n_envs"
