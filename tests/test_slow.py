"""Slow end-to-end checks (``make test-slow``): real learning, not only running."""

import pytest

from tests.test_training import smoke_cfg

pytestmark = pytest.mark.slow

#: Step budget for free space: the shipped run passed 0.8 success well before it (see
#: results/policies/freespace/learning_curve.csv); ~8 min on one core.
FREESPACE_BUDGET = 40_000


def test_free_space_learns_to_reach_targets_within_the_budget(tmp_path):
    from microbot_rl.nav.training import train

    cfg = smoke_cfg(
        tmp_path,
        "env=freespace",
        "name=slow_freespace",
        "seed=1",
        f"total_timesteps={FREESPACE_BUDGET}",
        "algo.learning_starts=2000",
        "algo.batch_size=128",
        "algo.buffer_size=100000",
        "curriculum.t_d=300",
        "callbacks.eval.eval_freq=20000",
        "callbacks.eval.n_episodes=100",
        "callbacks.eval.max_steps=200",
        "callbacks.checkpoint.save_freq=20000",
    )
    summary = train(cfg, tmp_path / "run")
    assert summary["final_eval"]["free/success"] >= 0.8
