"""Figs. S4-S6: the turning-radius rescaling, the flow remapping, and the figures on small
settings."""

import dataclasses
import json

import numpy as np
import pandas as pd
import pytest
from omegaconf import open_dict

from microbot_rl import FreeSpace, RobotParams, Scene, VoxelSensor
from microbot_rl.control.baselines import DirectSteering
from microbot_rl.control.flow import FlowRemapped, ground_speed
from microbot_rl.control.learned import LearnedController
from microbot_rl.control.rollout import rollout
from microbot_rl.control.turning import TurningRescaled, trained_frame_physics
from microbot_rl.errors import ConfigError
from microbot_rl.experiments.cases import LATTICE
from microbot_rl.experiments.figS5 import FigS5Case
from microbot_rl.experiments.runner import run
from microbot_rl.nav.policy import load_policy
from microbot_rl.world.simulator import Simulator
from tests.helpers import ROOT, compose_cfg

TRAINED = RobotParams()  # R = v_sp / w_max = 1 a
TARGETS = np.array([[-30.0, 0.0, 0.0], [10.0, 25.0, -5.0], [0.0, -8.0, 30.0], [3.0, 2.0, 0.0]])


@pytest.mark.parametrize("radius", [2.0, 4.0])
@pytest.mark.parametrize("vary", ["w_max", "v_sp"])
def test_a_robot_at_radius_R_is_the_trained_robot_scaled_by_R_noise_included(radius, vary):
    """The derivation in control/turning.py, in the simulator: the rescaled controller drives
    the R robot along exactly R times the trajectory of the trained R = 1 robot in the primed
    picture (trained_frame_physics), with the same random numbers."""
    change = {"w_max": TRAINED.v_sp / radius} if vary == "w_max" else {"v_sp": TRAINED.w_max * radius}
    physics = dataclasses.replace(TRAINED, noise=True, **change)
    physics = dataclasses.replace(physics, flow=(0.0, 0.3 * physics.v_sp, 0.0))
    assert physics.turning_radius == pytest.approx(radius)
    primed = trained_frame_physics(TRAINED, physics)
    assert (primed.v_sp, primed.w_max) == (TRAINED.v_sp, TRAINED.w_max)
    assert primed.n_substeps == physics.n_substeps
    trained_controller = DirectSteering(primed)  # a feedback law of (p, target - r)
    n, ori = len(TARGETS), np.tile([1.0, 0.0, 0.0], (len(TARGETS), 1))
    real = rollout(
        TurningRescaled(trained_controller, TRAINED, physics),
        Scene(FreeSpace()),
        np.zeros((n, 3)),
        ori,
        physics,
        VoxelSensor(),
        lambda p: TARGETS,
        60,
        seed=7,
    )
    reference = rollout(
        trained_controller,
        Scene(FreeSpace()),
        np.zeros((n, 3)),
        ori,
        primed,
        VoxelSensor(),
        lambda p: TARGETS / radius,
        60,
        seed=7,
    )
    np.testing.assert_allclose(real, radius * reference, atol=1e-7)
    assert np.abs(real).max() > 20  # the robots went somewhere


@pytest.fixture(scope="module")
def freespace_policy():
    return load_policy(ROOT / "results" / "policies" / "freespace")


@pytest.mark.parametrize("radius", [1.0, 2.0, 4.0])
def test_the_policy_s_commands_turn_the_robot_on_a_circle_of_radius_R(freespace_policy, radius):
    """Target behind the robot: the rescaled R = 1 policy commands a turn; the simulator turns
    the robot on a circle of radius R / |u| (R where the command is saturated)."""
    physics = dataclasses.replace(freespace_policy.physics, noise=False, w_max=freespace_policy.physics.v_sp / radius)
    controller = TurningRescaled(LearnedController(freespace_policy), freespace_policy.physics, physics)
    sim = Simulator(Scene(FreeSpace()), physics, n_robots=1)
    sim.reset(np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]))
    target = np.array([[-40.0, 0.5, 0.0]])
    radii = []
    for _ in range(4):
        pos, ori = sim.pos.copy(), sim.ori.copy()
        voxels = freespace_policy.sensor.sense(Scene(FreeSpace()).arrays, pos, ori)
        u = np.clip(controller.act(pos, ori, voxels, target), -1, 1)
        sim.step(u)
        turned = np.arccos(np.clip(np.sum(ori * sim.ori), -1, 1))
        # the chord of an arc of radius r and angle turned
        chord = np.linalg.norm(sim.pos - pos)
        radii.append((chord / (2 * np.sin(turned / 2)), np.linalg.norm(u)))
    measured, command = np.array(radii).T
    # (the sub-steps move along chords: the circle is R (1 + (w dt)^2 / 24), 4e-4 at R = 1)
    np.testing.assert_allclose(measured, radius / command, rtol=1e-3)
    assert command.max() > 0.99  # the policy turns at (nearly) its full rate: radius ~R


def test_the_remapped_robot_crosses_the_flow_straight_at_the_target_at_the_ground_speed():
    flow = 0.8 * 100.0 * np.array([1.0, 1.0, 1.0]) / np.sqrt(3)
    physics = RobotParams(noise=False, flow=tuple(flow))
    targets = np.array([[-30.0, 0.0, 0.0], [0.0, 30.0, -30.0], [30.0, -30.0, 0.0]])
    n = len(targets)
    cosines, speeds = {}, {}
    for remap in (False, True):
        c = DirectSteering(physics)
        c = FlowRemapped(c, physics) if remap else c
        traj = rollout(
            c,
            Scene(FreeSpace()),
            np.zeros((n, 3)),
            np.tile([1.0, 0, 0], (n, 1)),
            physics,
            VoxelSensor(),
            lambda p: targets,
            40,
        )
        step = traj[1:] - traj[:-1]
        to_target = targets[None] - traj[:-1]
        going = np.linalg.norm(to_target, axis=2) > 6.0  # before arrival
        going[:5] = False  # after the first turn
        cos = np.sum(step * to_target, axis=2) / np.linalg.norm(step, axis=2) / np.linalg.norm(to_target, axis=2)
        cosines[remap] = cos[going]
        speeds[remap] = (np.linalg.norm(step, axis=2) / physics.t_c)[going]
        g = ground_speed(to_target, flow, physics.v_sp)[going]
        if remap:
            np.testing.assert_allclose(speeds[remap], g, rtol=0.02)
    assert cosines[True].min() > 0.999  # the ground velocity points at the target
    assert cosines[False].min() < 0.95  # the plain steering is carried off the line


def test_ground_speed_is_the_swimming_left_along_the_line_plus_the_flow_along_it(rng):
    """Another derivation: to move along d, swim against the flow's part across d,
    ``v_sp p_perp = -v_f_perp``; what is left of v_sp goes along d, plus the flow's part."""
    flow = np.array([50.0, -20.0, 10.0])
    d = rng.normal(size=(500, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    along = d @ flow
    across = np.linalg.norm(flow - along[:, None] * d, axis=1)
    expected = np.sqrt(100.0**2 - across**2) + along
    np.testing.assert_allclose(ground_speed(d, flow, 100.0), expected)
    assert np.all(ground_speed(-flow, 2.5 * flow, 100.0) == 0)  # the flow outruns the robot


# ------------------------------------------------------------------ the figures, small settings


def figure_cfg(tmp_path, figure: str, keep: list[str], *overrides: str):
    """The figure's config with only the cases ``keep``, writing under ``tmp_path``."""
    cfg = compose_cfg("reproduce", tmp_path, [f"figure={figure}", "stage=all", *overrides])
    with open_dict(cfg):
        cfg.out_dir = str(tmp_path / figure)
        cfg.cases = {k: cfg.cases[k] for k in keep}
    return cfg


def test_figS4_small_run_gives_arrivals_steps_and_the_hovering_radius_scaling_with_R(tmp_path):
    keep = ["R1", "R4", "R4_plain"]
    cfg = figure_cfg(tmp_path, "figS4", keep, "params.repeats=2", "params.steps=40")
    run(cfg)
    table = pd.read_csv(tmp_path / "figS4" / "metrics.csv").set_index("case")
    assert set(table.index) == set(keep)
    for col in (
        "arrived_fraction",
        "arrival_steps",
        "steps_over_straight_line",
        "arrived_scaled_fraction",
        "hover_distance",
        "straight_line_steps",
        "arrival_steps_ci_low",
        "arrival_steps_ci_high",
    ):
        assert col in table
    np.testing.assert_allclose(table.w_max, 100.0 / table.turning_radius)
    assert (table.n_repeats == 2).all() and (table.n_targets == 26).all()
    straight = np.linalg.norm(LATTICE, axis=1).mean() / 2.0
    np.testing.assert_allclose(table.straight_line_steps, straight, rtol=1e-4)
    assert table.loc["R1", "arrived_fraction"] == 1.0
    assert table.loc["R1", "steps_over_straight_line"] < 1.3
    # the rescaled robot hovers on circles R times the trained one's
    ratio = table.loc["R4", "hover_distance"] / table.loc["R1", "hover_distance"]
    assert 2.5 < ratio < 5.0
    assert (tmp_path / "figS4" / "figS4.png").is_file()


def test_figS5_small_run_compares_remapped_and_plain_against_the_flow_optimum(tmp_path):
    keep = ["still", "x_0.8", "x_0.8_remap", "diag_0.5_remap"]
    cfg = figure_cfg(tmp_path, "figS5", keep, "params.repeats=2", "params.steps=40")
    run(cfg)
    table = pd.read_csv(tmp_path / "figS5" / "metrics.csv").set_index("case")
    assert set(table.index) == set(keep)
    for col in (
        "arrived_fraction",
        "arrival_steps",
        "steps_over_optimal",
        "flow_optimal_steps",
        "straight_line_steps",
        "n_repeats",
    ):
        assert col in table
    still = table.loc["still"]
    assert still.flow_optimal_steps == pytest.approx(still.straight_line_steps, rel=1e-4)
    g = ground_speed(LATTICE, np.array([80.0, 0, 0]), 100.0)
    expected = np.mean(np.linalg.norm(LATTICE, axis=1) / (g * 0.02))
    assert table.loc["x_0.8", "flow_optimal_steps"] == pytest.approx(expected, rel=1e-4)
    assert table.loc["diag_0.5_remap", "direction"] == "(1 1 1)"
    assert table.loc["still", "direction"] == "none"
    assert table.arrived_fraction.between(0, 1).all()
    with pytest.raises(ConfigError, match=r"cases\.bad\.flow"):
        FigS5Case(flow=1.2).flow_vector("bad", 100.0)


def test_figS6_small_run_gives_success_with_its_interval_and_the_drift(tmp_path):
    keep = ["f5_still", "f5_across0.5", "f5_across0.5_remap"]
    cfg = figure_cfg(
        tmp_path,
        "figS6",
        keep,
        "params.n_robots=2",
        "params.length=40",
        "params.path_steps=30",
        "params.map_seeds=[3001,3002]",
    )
    run(cfg)
    table = pd.read_csv(tmp_path / "figS6" / "metrics.csv").set_index("case")
    assert set(table.index) == set(keep)
    for col in (
        "success_fraction",
        "success_fraction_ci_low",
        "success_fraction_ci_high",
        "speed_ratio",
        "drift",
        "optimal_speed_ratio",
        "predicted_drift_plain",
    ):
        assert col in table
    assert (table.n_maps == 2).all()
    across = table.loc["f5_across0.5"]
    assert across.optimal_speed_ratio == pytest.approx(np.sqrt(0.75), abs=1e-4)
    assert across.predicted_drift_plain == pytest.approx(0.5 * across.d_s)
    assert table.loc["f5_still", "optimal_speed_ratio"] == 1.0
    assert across.drift > 0  # carried along the cross flow
    record = json.loads((tmp_path / "figS6" / "cases" / "f5_across0.5_remap.json").read_text())
    assert record["physics"]["flow"] == [50.0, 0.0, 0.0] and record["spec"]["remap"]


def test_a_bad_flow_in_figS6_names_its_key(tmp_path):
    cfg = figure_cfg(tmp_path, "figS6", ["f5_still"], "++cases.f5_still.flow=[0.0,1.5]")
    with pytest.raises(ConfigError, match=r"cases.f5_still.flow"):
        run(cfg)
