"""Going somewhere in a network: graph routes, Algorithm 1 along them, the local flow remap,
the time-optimal reference and the registered network env."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
from skimage.graph import MCP_Geometric

import microbot_rl
from microbot_rl.control.baselines import DirectSteering, PointRouteOracle
from microbot_rl.control.flow import FlowRemapped, flow_heading
from microbot_rl.control.follower import PathFollower
from microbot_rl.control.network_routes import TargetSite, plan_network_route, site_point
from microbot_rl.control.rollout import rollout
from microbot_rl.control.time_optimal import time_optimal
from microbot_rl.world.flow import FlowParams, PoiseuilleTube, UniformFlow
from microbot_rl.world.network import VesselNetwork, bifurcating_tree
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import StraightVessel
from microbot_rl.world.voxel_sensor import VoxelSensor

QUIET = RobotParams(noise=False)


def y_network() -> VesselNetwork:
    """A trunk along z (node 0 -> 1) splitting into a left (1 -> 2) and a right (1 -> 3) branch,
    the right one reached through a detour node (3 -> 4)."""
    nodes = [[0, 0, 0], [0, 0, 60], [-40, 0, 100], [40, 0, 100], [40, 0, 150]]
    return VesselNetwork(nodes, [[0, 1], [1, 2], [1, 3], [3, 4]], [10.0, 8.0, 8.0, 8.0])


def test_route_takes_the_branches_to_the_site_and_ends_there():
    net = y_network()
    route = plan_network_route(net, TargetSite(3, 0.5))
    assert route.edges == (0, 2, 3)
    assert route.nodes == (0, 1, 3)
    assert np.allclose(route.path.point(0.0), net.nodes[0])
    assert np.allclose(route.path.point(route.path.q_end), [40, 0, 125])
    assert np.allclose(site_point(net, TargetSite(3, 0.5)), [40, 0, 125])
    expected = 60 + np.hypot(40, 40) + 25
    assert route.length == pytest.approx(expected) and route.path.q_end == pytest.approx(expected)
    # The route passes through the junction node 1 and node 3.
    for node in (1, 3):
        assert np.min(np.linalg.norm(route.path.points - net.nodes[node], axis=1)) < 1e-9
    left = plan_network_route(net, TargetSite(1, 0.25))
    assert left.edges == (0, 1) and np.allclose(left.path.point(left.path.q_end), [-10, 0, 70])


def test_route_to_a_site_enters_its_edge_from_the_nearer_end():
    # A site on the trunk near its far end is reached along the trunk alone, not via node 1.
    net = y_network()
    trunk = plan_network_route(net, TargetSite(0, 0.9))
    assert trunk.edges == (0,) and trunk.length == pytest.approx(54.0)
    with pytest.raises(ValueError, match="edge 7"):
        plan_network_route(net, TargetSite(7, 0.5))


def test_route_in_a_generated_tree_follows_the_tree_to_each_leaf():
    tree = bifurcating_tree(generations=2, root_radius=25.0, min_radius=12.0, root_length=60.0, seed=3)
    for leaf in tree.outlets:
        e = int(np.flatnonzero((tree.edges == leaf).any(axis=1))[0])
        route = plan_network_route(tree, TargetSite(e, 1.0))
        assert route.nodes[0] == tree.inlets[0]
        assert np.allclose(route.path.point(route.path.q_end), tree.nodes[leaf])
        # A tree has one path: its length is the sum of its edges'.
        assert route.length == pytest.approx(float(np.sum(tree.edge_length[list(route.edges)])))
        piece, *_ = tree.locate(route.path.sample(2.0))
        assert np.all(piece >= 0), "the route leaves the lumen"


def test_algorithm1_with_direct_steering_reaches_a_downstream_site_in_a_network():
    tree = bifurcating_tree(generations=2, root_radius=25.0, min_radius=12.0, root_length=60.0, seed=0)
    leaf = int(tree.outlets[0])
    e = int(np.flatnonzero((tree.edges == leaf).any(axis=1))[0])
    route = plan_network_route(tree, TargetSite(e, 0.7))
    goal = route.path.point(route.path.q_end)
    scene = Scene(tree)
    start = route.path.point(np.array([5.0]))
    heading = route.path.point(np.array([6.0])) - start
    follower = PathFollower(route.path, 10.0, 1)
    flow = FlowParams("poiseuille", 0.25)
    traj = rollout(
        FlowRemapped(DirectSteering(QUIET), QUIET, flow.field(tree, QUIET.flow, QUIET.v_sp)),
        scene,
        start,
        heading / np.linalg.norm(heading),
        QUIET,
        VoxelSensor(),
        follower.targets,
        4000,
        done=lambda pos: np.linalg.norm(pos - goal, axis=1) < 3.0,
        flow=flow,
    )
    assert np.linalg.norm(traj[-1, 0] - goal) < 3.0
    assert not scene.blocked(traj[:, 0]).any()


def test_the_point_route_oracle_reaches_a_site_in_a_network():
    tree = bifurcating_tree(generations=2, root_radius=25.0, min_radius=12.0, root_length=60.0, seed=0)
    leaf = int(tree.outlets[0])
    e = int(np.flatnonzero((tree.edges == leaf).any(axis=1))[0])
    route = plan_network_route(tree, TargetSite(e, 0.7))
    goal = route.path.point(route.path.q_end)
    start = route.path.point(np.array([5.0]))
    scene = Scene(tree)
    oracle = PointRouteOracle(QUIET)
    traj = rollout(
        oracle,
        scene,
        start,
        np.array([[0.0, 0.0, 1.0]]),
        QUIET,
        VoxelSensor(),
        oracle.route_targets(scene, start, goal[None]),
        4000,
        done=lambda pos: np.linalg.norm(pos - goal, axis=1) < 3.0,
    )
    assert np.linalg.norm(traj[-1, 0] - goal) < 3.0
    assert not scene.blocked(traj[:, 0]).any()


def test_local_flow_remap_equals_the_uniform_one_in_a_uniform_field():
    rng = np.random.default_rng(0)
    pos, targets = rng.normal(size=(8, 3)) * 10, rng.normal(size=(8, 3)) * 10
    physics = dataclasses.replace(QUIET, flow=(0.3, -0.2, 0.5))

    class Echo:
        needs_voxels = False

        def reset(self, pos):
            pass

        def act(self, pos, ori, voxels, targets):
            return targets

    plain = FlowRemapped(Echo(), physics).act(pos, None, None, targets)
    field = FlowRemapped(Echo(), physics, UniformFlow(physics.flow)).act(pos, None, None, targets)
    assert np.array_equal(plain, field)
    # Per-robot flows: each robot's heading is the uniform remap with its own flow.
    flows = rng.normal(size=(8, 3)) * 0.4
    rel = targets - pos
    rows = np.array([flow_heading(rel[k], flows[k], 1.0) for k in range(8)])
    assert np.allclose(flow_heading(rel, flows, 1.0), rows)


def test_local_flow_remap_reads_the_flow_at_each_robot():
    # In a Poiseuille tube a robot on the axis sees 2 U, one near the wall almost none.
    physics = QUIET
    v = physics.v_sp
    tube = PoiseuilleTube(0.4 * v, 10.0)

    class Echo:
        needs_voxels = False

        def reset(self, pos):
            pass

        def act(self, pos, ori, voxels, targets):
            return targets

    pos = np.array([[0.0, 0.0, 5.0], [9.9, 0.0, 5.0]])
    targets = pos + np.array([10.0, 0.0, 0.0])
    virtual = FlowRemapped(Echo(), physics, tube).act(pos, None, None, targets)
    heading = (virtual - pos) / 10.0
    assert np.allclose(heading[0], flow_heading(np.array([1.0, 0, 0]), np.array([0, 0, 0.8 * v]), v))
    assert np.allclose(heading[1], flow_heading(np.array([1.0, 0, 0]), tube.velocity(pos[1]), v))
    assert heading[0, 2] < -0.5 and abs(heading[1, 2]) < 0.05


@pytest.mark.parametrize("u", [0.0, 0.3, 0.6])
def test_time_optimal_in_a_tube_with_axial_flow_is_the_analytic_time(u):
    scene = Scene(StraightVessel(4.0, 32.0))
    flow = UniformFlow((0.0, 0.0, u))
    down = time_optimal(scene, flow, 1.0, (0, 0, 4), (0, 0, 28))
    up = time_optimal(scene, flow, 1.0, (0, 0, 28), (0, 0, 4))
    assert down.time == pytest.approx(24.0 / (1.0 + u), rel=1e-9)
    assert up.time == pytest.approx(24.0 / (1.0 - u), rel=1e-9)
    assert np.allclose(down.path[0], [0, 0, 4]) and np.allclose(down.path[-1], [0, 0, 28])


def test_time_optimal_without_flow_is_the_shortest_path_over_v_sp():
    scene = Scene(StraightVessel(6.0, 30.0))
    v = 2.0
    r = time_optimal(scene, UniformFlow(), v, (-3, -3, 3), (3, 3, 27))
    # The same free voxels' shortest path by scikit-image's independent Dijkstra.
    free = np.isfinite(r.field)
    s, g = (tuple(np.round((p - r.low) / r.resolution).astype(int)) for p in (r.path[0], r.path[-1]))
    assert np.allclose(r.path[0], [-3, -3, 3]) and np.allclose(r.path[-1], [3, 3, 27])
    lengths, _ = MCP_Geometric(np.where(free, 1.0, np.inf), fully_connected=True).find_costs([s])
    assert r.time * v == pytest.approx(lengths[g], rel=1e-9)
    straight = np.linalg.norm([6, 6, 24])
    assert straight - 1e-9 <= r.time * v <= 1.15 * straight
    hops = np.linalg.norm(np.diff(r.path, axis=0), axis=1)
    assert r.time == pytest.approx(hops.sum() / v)


def test_time_optimal_stops_where_the_flow_outruns_the_robot():
    scene = Scene(StraightVessel(3.0, 20.0))
    r = time_optimal(scene, UniformFlow((0.0, 0.0, 1.5)), 1.0, (0, 0, 16), (0, 0, 4))
    assert r.time == np.inf and len(r.path) == 0
    assert time_optimal(scene, UniformFlow((0.0, 0.0, 1.5)), 1.0, (0, 0, 4), (0, 0, 16)).time == pytest.approx(12 / 2.5)


class _Slab:
    """Open space but for the slab ``|x - 5| < 0.5`` (blocks the voxel centres at x = 5 only)."""

    def __init__(self, slab: bool) -> None:
        self.slab = slab

    def blocked(self, points):
        points = np.asarray(points, dtype=float)
        return (np.abs(points[..., 0] - 5.0) < 0.5) if self.slab else np.zeros(points.shape[:-1], dtype=bool)


def test_time_optimal_crosses_a_flow_faster_than_the_robot_only_with_the_wider_stencil():
    """In a uniform flow of 3.5 v_sp along (2, 1, 0) the ground velocity lies within 16.6° of it:
    no 26-neighbour direction does (the nearest, (1, 1, 0), is 18.4° off), so the 26-stencil
    finds the downstream point unreachable; reach 2 holds (2, 1, 0) itself and gives the exact
    L / (v_sp + u)."""
    e = np.array([2.0, 1.0, 0.0]) / np.sqrt(5.0)
    flow, box = UniformFlow(3.5 * e), (np.array([-2.0, -2.0, -2.0]), np.array([26.0, 14.0, 2.0]))
    goal = np.array([24.0, 12.0, 0.0])
    assert time_optimal(_Slab(False), flow, 1.0, (0, 0, 0), goal, box=box).time == np.inf
    r = time_optimal(_Slab(False), flow, 1.0, (0, 0, 0), goal, box=box, reach=2)
    assert r.time == pytest.approx(np.linalg.norm(goal) / 4.5, rel=1e-9)
    # reach=None picks the wider stencil in this flow (> sqrt(2) v_sp), the 26 neighbours in a slow one.
    assert time_optimal(_Slab(False), flow, 1.0, (0, 0, 0), goal, box=box, reach=None).time == r.time
    slow = UniformFlow(1.4 * e)
    assert time_optimal(_Slab(False), slow, 1.0, (0, 0, 0), goal, box=box, reach=None).time == pytest.approx(
        time_optimal(_Slab(False), slow, 1.0, (0, 0, 0), goal, box=box).time, rel=1e-12
    )
    # A long edge never jumps an obstacle its ends miss: the slab stops both stencils.
    box = (np.array([0.0, -3.0, -3.0]), np.array([10.0, 3.0, 3.0]))
    for reach in (1, 2):
        assert time_optimal(_Slab(True), UniformFlow(), 1.0, (0, 0, 0), (10, 0, 0), box=box, reach=reach).time == np.inf
    assert time_optimal(_Slab(False), UniformFlow(), 1.0, (0, 0, 0), (10, 0, 0), box=box, reach=2).time == pytest.approx(10.0)


def test_time_optimal_in_poiseuille_flow_rides_the_axis_downstream():
    scene = Scene(StraightVessel(5.0, 40.0))
    tube = PoiseuilleTube(0.25, 5.0)
    r = time_optimal(scene, tube, 1.0, (3, 0, 4), (3, 0, 36))
    # Faster than swimming straight along the slow off-axis line, by moving toward the axis.
    off_axis = 32.0 / (1.0 + float(tube.velocity(np.array([3.0, 0, 20]))[2]))
    assert r.time < off_axis
    assert np.min(np.abs(r.path[:, 0])) < 3.0


def test_network_env_passes_the_checkers_and_moves_with_the_flow():
    from gymnasium.utils.env_checker import check_env as gym_check
    from stable_baselines3.common.env_checker import check_env as sb3_check

    assert "microbot_rl/VesselNetworkNav-v0" in microbot_rl.ENV_IDS
    env = gym.make("microbot_rl/VesselNetworkNav-v0", flow=FlowParams("poiseuille", 0.5), noise=False)
    gym_check(env.unwrapped, skip_render_check=True)
    sb3_check(env.unwrapped, warn=True)
    obs, _ = env.reset(seed=1)
    assert isinstance(env.unwrapped.scenes[0].vessel, VesselNetwork)
    assert env.observation_space.contains(obs)
    sim = env.unwrapped._sim
    assert not sim.flow.uniform
    env.close()
