"""Every reported metric on constructed trajectories whose answer is known exactly."""

import numpy as np
import pytest

from microbot_rl.evaluation.metrics import (
    dtw_deviation,
    elevation_speed_ratio,
    first_arrival,
    hovering_distance,
    path_progress,
    reached_end,
    reached_part,
    speed_ratio,
)
from microbot_rl.evaluation.stats import binomial_ci, mean_ci, success_ci, summarise_over_maps
from microbot_rl.world.paths import PatrolPath, StraightPath

V_SP, T_C = 100.0, 0.02  # a/tau, tau: 2 a per control step


def along(samples: np.ndarray, step: float) -> np.ndarray:
    """Positions of a robot moving exactly along the samples, ``step`` (a) per control step."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(samples, axis=0), axis=1))])
    q = np.arange(0.0, s[-1], step)
    return np.stack([np.interp(q, s, samples[:, d]) for d in range(3)], axis=1)


def test_a_straight_line_at_v_sp_has_speed_ratio_one_and_reaches_the_end():
    samples = StraightPath([0, 0, 1.0], [0, 0, 499.0]).sample(0.25)
    traj = along(samples, V_SP * T_C)
    assert speed_ratio(traj, samples, T_C, V_SP) == pytest.approx(1.0, abs=1e-3)
    ok, step = reached_end(traj, samples[-1], 3.0)
    assert ok and step == 248  # z = 1 + 2k first exceeds 499 - 3 at k = 248


def test_a_robot_that_stops_halfway_is_not_successful_and_its_progress_stops():
    samples = StraightPath([0, 0, 1.0], [0, 0, 499.0]).sample(0.25)
    half = along(samples[: len(samples) // 2], 2.0)
    traj = np.concatenate([half, np.repeat(half[-1:], 200, axis=0)])
    ok, step = reached_end(traj, samples[-1], 3.0)
    assert not ok and step == -1
    np.testing.assert_allclose(path_progress(traj[-5:], samples), half[-1, 2] - 1.0, atol=0.13)
    assert speed_ratio(traj, samples, T_C, V_SP) < 0.7


def test_exact_patrol_at_v_sp_has_elevation_ratio_one_and_zero_deviation():
    samples = PatrolPath(z_end=40.0, z_start=1.0).sample(0.25)
    traj = along(samples, V_SP * T_C)
    assert elevation_speed_ratio(traj, samples, T_C, V_SP) == pytest.approx(1.0, abs=0.02)
    assert np.max(dtw_deviation(traj, samples)) < 0.13  # within half a sample spacing
    # Half the speed: half the ratio.
    slow = along(samples, V_SP * T_C / 2)
    assert elevation_speed_ratio(slow, samples, T_C, V_SP) == pytest.approx(0.5, abs=0.02)


def test_dtw_deviation_of_a_shifted_copy_is_the_shift():
    line = np.stack([np.zeros(200), np.zeros(200), np.linspace(0, 100, 200)], axis=1)
    shifted = line + np.array([3.0, -4.0, 0.0])  # perpendicular to the line: |shift| = 5
    np.testing.assert_allclose(dtw_deviation(shifted, line), 5.0, atol=1e-9)


def test_reached_part_stops_at_the_highest_point():
    samples = StraightPath([0, 0, 0.0], [0, 0, 100.0]).sample(1.0)
    part = reached_part(samples, np.array([[0, 0, 0.0], [0, 0, 40.0], [0, 0, 30.0]]))
    assert part[-1, 2] == pytest.approx(40.0, abs=1.0)


def test_first_arrival_counts_control_steps_inf_norm():
    traj = np.zeros((6, 2, 3))
    traj[:, 0, 0] = [10, 8, 6, 4, 1.9, 0]
    traj[:, 1, 0] = 10
    np.testing.assert_array_equal(first_arrival(traj, np.zeros((2, 3)), 2.0), [4, -1])


def test_hovering_distance_of_a_circle_is_its_radius():
    phi = np.linspace(0, 20 * np.pi, 2000)
    traj = np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], axis=1) + np.array([5.0, 0, 0])
    assert hovering_distance(traj, [5.0, 0.0, 0.0], after=100) == pytest.approx(1.0)


def test_confidence_interval_across_maps():
    m, lo, hi = mean_ci([0.8, 0.9, 1.0, 0.9, 0.9])
    assert m == pytest.approx(0.9)
    # t(0.975, 4) = 2.776; sd = 0.0707; half = 2.776 * 0.0707 / sqrt(5) = 0.0878
    assert hi - m == pytest.approx(0.0878, abs=1e-3) and m - lo == pytest.approx(hi - m)
    assert np.isnan(mean_ci([0.5])[1])
    import pandas as pd

    per_map = pd.DataFrame({"case": ["a"] * 3 + ["b"] * 2, "x": [1.0, 2.0, 3.0, 5.0, 5.0]})
    table = summarise_over_maps(per_map, ["case"], ["x"])
    assert list(table.n_maps) == [3, 2] and list(table.x) == [2.0, 5.0]
    assert table.x_ci_low.iloc[1] == table.x_ci_high.iloc[1] == 5.0


def test_all_success_over_maps_and_robots_keeps_the_binomial_floor():
    # 5 maps x 20 robots, every one arrives: the maps agree exactly (t-interval [1, 1]), but 100
    # robots bound the success probability only from below, at 0.025 ** (1 / 100) = 0.9638.
    m, lo, hi = success_ci([1.0] * 5, [20] * 5)
    assert (m, hi) == (1.0, 1.0)
    assert lo == pytest.approx(0.025 ** (1 / 100), rel=1e-9) and lo < 1.0
    assert success_ci([0.0] * 5, [20] * 5) == pytest.approx((0.0, 0.0, 1 - 0.025 ** (1 / 100)))
    # more robots tighten the floor; one map leaves the interval undefined, as mean_ci's
    assert success_ci([1.0] * 5, [200] * 5)[1] > lo
    assert np.isnan(success_ci([1.0], [20])[1])


def test_success_interval_is_the_wider_of_the_maps_and_the_pooled_robots():
    fractions, robots = [0.2, 1.0, 1.0, 0.7, 1.0], [20] * 5
    t_mean, t_low, t_high = mean_ci(fractions, bounds=(0.0, 1.0))
    b_low, b_high = binomial_ci(78, 100)
    m, lo, hi = success_ci(fractions, robots)
    assert m == pytest.approx(t_mean) and (lo, hi) == (min(t_low, b_low), max(t_high, b_high))
    assert lo == t_low < b_low  # the maps disagree: their spread, not the robots', is the width
    # Clopper-Pearson's known case: 5 of 10 -> [0.187, 0.813]
    assert binomial_ci(5, 10) == pytest.approx((0.1871, 0.8129), abs=1e-4)
    import pandas as pd

    per_map = pd.DataFrame({"case": ["a"] * 5, "success_fraction": [1.0] * 5, "n_robots": [20] * 5})
    table = summarise_over_maps(per_map, ["case"], ["success_fraction"], trials={"success_fraction": "n_robots"})
    assert table.success_fraction_ci_low.iloc[0] == pytest.approx(0.025 ** (1 / 100))
    with pytest.raises(ValueError, match="successes"):
        binomial_ci(11, 10)


def test_time_to_quality_finds_the_first_evaluation_meeting_both_bars():
    import math

    import pandas as pd

    from microbot_rl.errors import ConfigError
    from microbot_rl.evaluation.training_speed import time_to_quality

    curve = pd.DataFrame(
        {
            "timesteps": [10, 20, 30, 40],
            "wall_s": [100.0, 200.0, 300.0, 400.0],
            "R50_f10/success": [0.90, 0.96, 0.97, 0.99],
            "R50_f10/mean_steps": [20.0, 20.0, 12.0, 11.0],
            "R50_f10/mean_optimal_steps": [10.0, 10.0, 10.0, 10.0],
        }
    )
    strict = time_to_quality(curve, "R50_f10", 0.95, 1.3, wall_offset=50.0)
    assert (strict["timesteps"], strict["wall_s"]) == (30.0, 350.0)
    loose = time_to_quality(curve, "R50_f10", 0.95)
    assert loose["timesteps"] == 20.0 and loose["best_ratio_at_success"] == 1.1
    never = time_to_quality(curve, "R50_f10", 0.95, 1.05)
    assert math.isnan(never["wall_s"]) and math.isnan(never["timesteps"])
    with pytest.raises(ConfigError, match="R12_f10"):
        time_to_quality(curve, "R12_f10")


def test_passed_within_counts_a_robot_carried_through_the_ball_between_steps():
    from microbot_rl.evaluation.metrics import passed_within

    goal = np.array([0.0, 1.0, 0.0])
    # Moves of ~6 a along x, 1 a from the goal: no control step lies within 1.5 a of it (the
    # nearest is 2.8 a away), but the move from x = -3.4 to 2.6 passes 1 a from it.
    traj = np.array([[-7.5, 0, 0], [-2.5 - 0.9, 0, 0], [2.5 - 0.9 + 1.0, 0, 0], [6.0, 0, 0]])
    assert not reached_end(traj, goal, 1.5)[0]
    assert passed_within(traj, goal, 1.5) == (True, 2)
    assert passed_within(traj, goal, 0.9) == (False, -1)
    assert passed_within(traj[::-1], goal, 1.5) == (True, 2)
    assert passed_within(np.array([[0.0, 0.5, 0.0], [9.0, 0, 0]]), goal, 1.0) == (True, 0)
