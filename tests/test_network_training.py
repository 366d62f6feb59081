"""Training in vessel networks with blood flow: each map of a mixture in its own flow, scaled per
episode (Stokes flow is linear in its drive), the robot advected by the local flow, and starts
and targets inside the free lumen, the targets along it."""

from __future__ import annotations

import numpy as np
import pytest

from microbot_rl.errors import ConfigError
from microbot_rl.nav.registration import map_flows, vessel_env
from microbot_rl.nav.task import ReachTarget
from microbot_rl.world.flow import FlowParams, NetworkFlow, PoiseuilleTube
from microbot_rl.world.network import VesselNetwork, bifurcating_tree
from microbot_rl.world.paths import random_path_through
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import StraightVessel

QUIET = RobotParams(noise=False)
POISEUILLE = FlowParams("poiseuille", 0.5)


def y_network() -> VesselNetwork:
    """A trunk of radius 10 a along z (node 0, the inlet, to node 1) splitting into two branches."""
    return VesselNetwork([[0, 0, 0], [0, 0, 60], [-30, 0, 100], [30, 0, 100]], [[0, 1], [1, 2], [1, 3]], [10.0, 8.0, 8.0])


def network_env(flow_scale=(1.0, 1.0), **maps):
    """The training env of :func:`vessel_env` on a named mixture (noise off)."""
    return vessel_env(maps, physics=QUIET, task=ReachTarget(3.0, 2.0, 40.0, lookahead=(10.0, 25.0)), flow_scale=flow_scale)


def test_a_scaled_field_scales_every_velocity_and_vorticity():
    net = y_network()
    field = POISEUILLE.field(net, (0.0, 0.0, 0.0), 100.0)
    pts = np.array([[0.0, 3.0, 30.0], [-15.0, 2.0, 80.0], [14.0, -1.0, 79.0]])
    for factor in (0.0, 0.3, 1.7):
        scaled = field.scaled(factor)
        assert isinstance(scaled, NetworkFlow) and np.allclose(scaled.edge_flow, factor * field.edge_flow)
        assert np.allclose(scaled.velocity(pts), factor * field.velocity(pts), atol=1e-12)
        assert np.allclose(scaled.vorticity(pts), factor * field.vorticity(pts), atol=1e-12)
    assert np.array_equal(field.velocity(pts), POISEUILLE.field(net, (0.0, 0.0, 0.0), 100.0).velocity(pts))  # unchanged
    assert PoiseuilleTube(2.0, 5.0).scaled(0.25).mean_speed == 0.5
    with pytest.raises(ValueError, match="factor"):
        field.scaled(-1.0)


def test_each_named_map_gets_its_own_flow_and_the_rest_the_env_flow():
    tube = WorldSpec(StraightVessel(10.0, 60.0))
    maps = {
        "net": {"world": WorldSpec(y_network()), "flow": {"kind": "poiseuille", "mean_speed": 1.0}},
        "tube": {"world": tube},
    }
    assert map_flows(maps, POISEUILLE) == [FlowParams("poiseuille", 1.0), POISEUILLE]
    assert map_flows([tube, tube], POISEUILLE) == [POISEUILLE, POISEUILLE]
    with pytest.raises(ConfigError, match=r"env\.maps\.net\.flow\.speed"):
        map_flows({"net": {"world": tube, "flow": {"kind": "poiseuille", "speed": 1.0}}}, POISEUILLE)
    env = network_env(net=maps["net"], tube=maps["tube"])
    assert not env._sims[0].flow.uniform and env._sims[1].flow.uniform


def test_the_training_env_in_a_network_moves_a_still_robot_by_the_local_flow():
    # zero action, no noise: the robot swims at v_sp along p and rides the Poiseuille flow,
    # u = 2 U (1 - r^2/R^2) e_z in the trunk (U = 0.5 v_sp there, every episode times its factor)
    env = network_env(flow_scale=(0.2, 1.0), net={"world": WorldSpec(y_network()), "flow": POISEUILLE})
    p, t_c, u_mean = env.physics, env.physics.t_c, 0.5 * env.physics.v_sp
    factors = []
    for seed in range(4):
        env.reset(seed=seed)
        sim = env._sim
        factor = sim.flow.velocity(np.array([0.0, 0.0, 30.0]))[2] / (2.0 * u_mean)
        factors.append(factor)
        sim.reset(np.array([[0.0, 0.0, 20.0]]), np.array([[0.0, 0.0, 1.0]]))  # on the axis, along it
        env.step(np.zeros(2))
        assert np.allclose(sim.pos[0], [0.0, 0.0, 20.0 + (p.v_sp + 2.0 * factor * u_mean) * t_c], atol=1e-9)
        assert np.allclose(sim.ori[0], [0.0, 0.0, 1.0], atol=1e-12)  # no vorticity on the axis
        sim.reset(np.array([[6.0, 0.0, 20.0]]), np.array([[0.0, 1.0, 0.0]]))  # off the axis, swimming round it
        env.step(np.zeros(2))
        r2 = 36.0 + (p.v_sp * t_c) ** 2 / 3.0  # the mean r^2 it crossed, x = 6 a, y = v_sp t
        assert sim.pos[0, 2] - 20.0 == pytest.approx(2.0 * factor * u_mean * (1.0 - r2 / 100.0) * t_c, rel=0.05)
        assert np.allclose(sim.pos[0, :2], [6.0, p.v_sp * t_c], atol=0.05)
    assert min(factors) >= 0.2 - 1e-12 and max(factors) <= 1.0 + 1e-12 and np.ptp(factors) > 0.05


def test_a_network_path_runs_along_the_centrelines_through_a_junction():
    net = y_network()
    rng = np.random.default_rng(0)
    ends = set()
    for _ in range(20):
        path = random_path_through(net, np.array([4.0, 0.0, 40.0]), rng, length=50.0)
        pts = path.points
        steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        assert path.q_end <= 50.0 + 1e-9 and np.all(steps <= 0.25 + 1e-9)
        piece, _, radial, _ = net.locate(pts)
        assert np.allclose(pts[0], [0.0, 0.0, 40.0])  # from the foot of the point on the axis
        assert np.all(piece >= 0) and np.allclose(np.linalg.norm(radial, axis=1), 0.0, atol=1e-9)
        ends.add(tuple(np.round(pts[-1]).astype(int)))
    # down to the inlet end (z = 0), or up through the junction into either branch
    assert (0, 0, 0) in ends and any(x < 0 for x, _, _ in ends) and any(x > 0 for x, _, _ in ends)


def test_starts_and_targets_in_a_network_are_inside_the_free_lumen_along_it():
    tree = bifurcating_tree(generations=2, root_radius=25.0, min_radius=12.0, root_length=60.0, seed=0)
    env = network_env(net={"world": WorldSpec(tree, 0.05, 0, 1.0), "flow": POISEUILLE})
    scene = env.scenes[0]
    assert scene.n_rbc > 0  # RBCs to be kept free of
    distances = []
    for seed in range(40):
        env.reset(seed=seed)
        start, target = env._sim.pos[0].copy(), env._target[0].copy()
        points = np.stack([start, target])
        assert not scene.blocked(points).any()
        piece, _, radial, radius = tree.locate(points)
        assert np.all(piece >= 0) and np.all(np.linalg.norm(radial, axis=1) < radius)
        assert np.linalg.norm(radial[1]) < 1e-9  # on a centreline: reached along the lumen
        distances.append(np.linalg.norm(target - start))
    distances = np.array(distances)
    assert np.mean((distances >= 10.0 - 1e-4) & (distances <= 25.5)) >= 0.8  # the lookahead; shorter at a terminal
