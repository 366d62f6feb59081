"""The low-level table's reference (the route oracle on the policies' episodes) and its
per-episode statistics (median steps over optimal, the share of slow episodes)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from microbot_rl import FreeSpace, RobotParams, Scene, StraightVessel, VoxelSensor
from microbot_rl.control.baselines import DirectSteering, PointRouteOracle
from microbot_rl.control.rollout import rollout
from microbot_rl.evaluation.lowlevel import (
    SLOW,
    episode_statistics,
    evaluate_lowlevel,
    summarise_rows,
)
from microbot_rl.evaluation.metrics import first_arrival


def wall_of_cells() -> Scene:
    # RBCs (padded radius 7 a) across the vessel at z = 30, with a gap at 7 < y < 13.
    centres = [[0, 0, 30.0], [7, 0, 30.0], [-7, 0, 30.0], [0, -7, 30.0], [7, -7, 30], [-7, -7, 30]]
    return Scene(StraightVessel(14.0, 60.0), centres, [[0, 0, 1.0]] * 6, [1.5] * 6)


def test_the_point_route_oracle_takes_each_robot_around_the_rbcs_direct_steering_hits():
    scene, physics = wall_of_cells(), RobotParams(noise=False)
    starts = np.array([[0.0, 0.0, 10.0], [3.0, -2.0, 12.0]])
    goals = np.array([[0.0, 0.0, 50.0], [-2.0, 1.0, 48.0]])
    ori = np.array([[0.0, 0.0, 1.0]] * 2)
    direct = rollout(DirectSteering(physics), scene, starts, ori, physics, VoxelSensor(), lambda p: goals, 150)
    assert np.all(first_arrival(direct, goals, 2.0) < 0)  # both stuck behind the wall
    oracle = PointRouteOracle(physics)
    traj = rollout(oracle, scene, starts, ori, physics, VoxelSensor(), oracle.route_targets(scene, starts, goals), 150)
    steps = first_arrival(traj, goals, 2.0)
    assert np.all(steps > 0)
    # Around the wall, not through it: longer than the straight line, but not by much.
    straight = np.linalg.norm(goals - starts, axis=1) / physics.step_length
    assert np.all(steps > straight - 1) and np.all(steps < 2.0 * straight)
    assert not scene.blocked(traj.reshape(-1, 3)).any()


def test_in_free_space_no_episode_is_slow_and_the_oracle_steers_as_directly():
    physics = RobotParams(noise=False)
    scene = Scene(FreeSpace())
    kw = dict(n_episodes=40, distance=(10.0, 25.0), max_steps=60, seed=5)
    direct = evaluate_lowlevel(DirectSteering(physics), scene, VoxelSensor(), physics, **kw)
    oracle = evaluate_lowlevel(PointRouteOracle(physics), scene, VoxelSensor(), physics, **kw)
    for r in (direct, oracle):
        assert r.success_fraction == 1.0 and r.slow_fraction == 0.0
        # The first turn (at most pi / (w_max t_c) = 1.6 steps) on >= 5 straight-line steps,
        # less the 2 a arrival threshold: between 0.7 and 1.35 of the optimum.
        assert 0.7 < r.median_steps_over_optimal < 1.35
    assert abs(direct.median_steps_over_optimal - oracle.median_steps_over_optimal) < 0.1


def test_a_few_slow_episodes_pull_the_mean_ratio_up_but_not_the_median():
    arrival = np.array([10, 11, 9, 40, -1])  # one trapped for 30 steps, one never arrives
    r = episode_statistics(arrival, np.full(5, 10.0))
    assert r.n_episodes == 5 and r.success_fraction == 0.8
    assert r.mean_steps / r.mean_optimal_steps == 70 / 40  # the tail: 1.75
    assert r.median_steps_over_optimal == 1.05
    assert r.slow_fraction == 0.25  # 40 > SLOW * 10
    assert SLOW == 2.0
    none = episode_statistics(np.array([-1, -1]), np.array([5.0, 6.0]))
    assert none.success_fraction == 0.0 and np.isnan(none.median_steps_over_optimal)


def test_the_table_gives_both_statistics_with_intervals_across_maps():
    rows = [
        {
            "policy": "p",
            "world": "w",
            "map_seed": s,
            "success_fraction": 1.0,
            "mean_steps": 10.0 + s,
            "mean_optimal_steps": 8.0,
            "steps_over_optimal": 1.2 + s,
            "median_steps_over_optimal": 1.1,
            "slow_fraction": 0.1 * s,
        }
        for s in range(3)
    ]
    table = summarise_rows(rows, 5)
    assert table.loc[0, "n_maps"] == 3
    assert table.loc[0, "slow_fraction"] == pytest.approx(0.1)
    assert table.loc[0, "slow_fraction_ci_low"] >= 0.0
    assert table.loc[0, "median_steps_over_optimal_ci_high"] == pytest.approx(1.1)
    # every episode of 3 maps x 5 arrived: the interval still admits failures (binomial floor)
    assert table.loc[0, "success_fraction_ci_low"] == pytest.approx(0.025 ** (1 / 15))


def test_the_table_is_the_same_on_one_process_or_two(tmp_path):
    from microbot_rl.evaluation.lowlevel import lowlevel_table
    from microbot_rl.world.spec import WorldSpec

    world = WorldSpec(StraightVessel(12.0, 40.0), 0.05, 3000)
    cases = [{"policy": "oracle", "world_name": "R12", "world": world, "distance": (5.0, 10.0)}]
    policies = {"oracle": PointRouteOracle(RobotParams())}
    args = (policies, cases, [3000, 3001], 4, 30, 2.0, 7, str(tmp_path))
    one = lowlevel_table(*args, n_jobs=1)
    two = lowlevel_table(*args, n_jobs=2)
    assert one.loc[0, "n_maps"] == 2 and one.loc[0, "success_fraction"] > 0
    pd.testing.assert_frame_equal(one, two)
