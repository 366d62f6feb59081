"""The held-states study: the critic's value where robots are held behind RBCs."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from microbot_rl.experiments.held import discounted_return, held_states, per_map
from tests.test_experiments import run_cli


def test_discounted_return_counts_steps():
    assert discounted_return(np.array([0, 1, 2]), 0.5).tolist() == [0.0, -1.0, -1.5]
    assert discounted_return(np.array([10**6]), 0.99)[0] == pytest.approx(-100.0)


def test_held_states_hand_trajectories():
    # robot 0 walks straight to its target and arrives at step 10; robot 1 walks for 5 steps
    # then stands still and never arrives
    n = 30
    walk = np.zeros((n + 1, 2, 3))
    walk[:, 0, 0] = np.minimum(np.arange(n + 1), 10) * 2.0
    walk[:, 1, 0] = np.minimum(np.arange(n + 1), 5) * 2.0
    targets = np.array([[20.0, 0.0, 0.0], [30.0, 0.0, 0.0]])
    arrival = np.array([10, -1])
    s = held_states(walk, targets, arrival, window=5, min_progress=2.0, stride=1)
    r0, r1 = s[s.robot == 0], s[s.robot == 1]
    assert r0.step.tolist() == list(range(10)) and not r0.held.any()
    assert (r0.penalised_steps == 10 - r0.step - 1).all() and not r0.censored.any()
    # robot 1 is held once the last 5 steps brought it less than 2 a closer: from step 10 on
    assert r1.loc[r1.held, "step"].tolist() == list(range(10, n))
    assert r1.censored.all() and (r1.penalised_steps == n - r1.step).all()
    assert np.allclose(r1.distance[r1.step >= 5], 20.0)


def test_return_is_the_discounted_sum_of_the_envs_rewards():
    from microbot_rl.evaluation.metrics import first_arrival
    from microbot_rl.nav.task import ReachTarget

    # a robot that reaches its target at step 7 (2 a a step) and hovers there
    n, gamma, task = 20, 0.9, ReachTarget(arrival_threshold=3.0)
    traj = np.zeros((n + 1, 1, 3))
    traj[:, 0, 2] = np.minimum(np.arange(n + 1) * 2.0, 14.0)
    target = np.array([[0.0, 0.0, 16.0]])
    arrival = first_arrival(traj, target, task.arrival_threshold)
    assert arrival[0] == 7
    # reward of the transition t -> t + 1, as the env computes it after the step
    rewards = task.compute_reward(traj[1:, 0], target[0])
    s = held_states(traj, target, arrival, window=3, min_progress=2.0, stride=1)
    for t, k in zip(s.step, s.penalised_steps, strict=True):
        actual = sum(gamma**j * r for j, r in enumerate(rewards[t:]))
        assert discounted_return(np.array([k]), gamma)[0] == pytest.approx(actual)


def test_per_map_splits_held_from_moving():
    states = pd.DataFrame(
        {
            "map_seed": [1, 1, 1, 2],
            "held": [True, False, False, True],
            "V": [-5.0, -3.0, -1.0, -4.0],
            "G": [-50.0, -3.0, -2.0, -40.0],
            "censored": [True, False, False, False],
        }
    )
    pm = per_map(states).set_index("map_seed")
    assert pm.loc[1, "held_fraction"] == pytest.approx(1 / 3)
    assert pm.loc[1, "optimism_held"] == pytest.approx(45.0)
    assert pm.loc[1, "optimism_moving"] == pytest.approx(0.5)
    assert pm.loc[2, "censored_held_fraction"] == 0.0


def test_held_study_runs_and_plots_from_saved_data(tmp_path, smoke_policy_dir):
    out = tmp_path / "held"
    case = f"+cases.R50_f10={{policy:{smoke_policy_dir},radius:50.0,map_seeds:[3001]}}"
    run_cli(
        "microbot_rl.cli.reproduce",
        "figure=held",
        "stage=all",
        f"out_dir={out}",
        "~cases",
        case,
        "params.n_episodes=6",
        "params.max_steps=30",
        "params.window=10",
        f"paths.scene_dir={tmp_path / 'scenes'}",
    )
    table = pd.read_csv(out / "metrics.csv")
    assert table.case.tolist() == ["R50_f10"] and table.n_maps.tolist() == [1]
    assert table.n_states.iloc[0] > 6
    (out / "held.png").unlink()
    run_cli("microbot_rl.cli.reproduce", "figure=held", "stage=plot", f"out_dir={out}")
    assert (out / "held.png").is_file()
