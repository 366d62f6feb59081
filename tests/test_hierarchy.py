"""High-level controller, baselines, flow remapping and path metrics."""

import itertools

import numpy as np
import pytest

from microbot_rl import FreeSpace, RobotParams, Scene, StraightVessel, VoxelSensor
from microbot_rl.control.baselines import DirectSteering, OracleRoute
from microbot_rl.control.flow import FlowRemapped, flow_heading
from microbot_rl.control.follower import PathFollower
from microbot_rl.control.planning import plan_route
from microbot_rl.control.rollout import rollout
from microbot_rl.evaluation.metrics import dtw_deviation, first_arrival, progress_slope
from microbot_rl.world.paths import PatrolPath, StraightPath


def follow(path, controller, scene, physics, n=1, steps=3000, d_s=15.0, seed=0):
    follower = PathFollower(path, d_s, n)
    history = []
    start = np.repeat(follower.samples[:1], n, axis=0)
    end = follower.samples[-1]
    traj = rollout(
        controller,
        scene,
        start,
        np.tile([0.0, 0.0, 1.0], (n, 1)),
        physics,
        VoxelSensor(),
        follower.targets,
        steps,
        seed=seed,
        record_targets=history,
        done=lambda p: (follower.index == follower.finished_index) & (np.linalg.norm(p - end, axis=1) < 3.0),
    )
    return traj, np.array(history), follower


def test_target_parameter_never_decreases_and_a_deterministic_robot_reaches_the_end():
    physics = RobotParams(noise=False)
    path = PatrolPath(z_end=20.0, z_start=1.0)
    traj, targets, follower = follow(path, DirectSteering(physics), Scene(FreeSpace()), physics)
    # Targets advance monotonically along the path samples.
    idx = [int(np.argmin(np.linalg.norm(follower.samples - t[0], axis=1))) for t in targets]
    assert np.all(np.diff(idx) >= 0)
    assert follower.index[0] == follower.finished_index
    assert np.linalg.norm(traj[-1, 0] - follower.samples[-1]) < 3.0
    # Targets sit d_s ahead while the path lasts.
    d = np.linalg.norm(targets[:, 0] - traj[:-1, 0], axis=1)
    assert np.all(d[np.array(idx) != follower.finished_index] >= 15.0 - 1e-9)


def test_straight_axis_path_in_a_vessel_is_followed_to_the_top():
    scene = Scene(StraightVessel(12.0, 120.0))
    physics = RobotParams(noise=True)
    traj, _, _ = follow(StraightPath([0, 0, 1.0], [0, 0, 119.0]), DirectSteering(physics), scene, physics, n=4, steps=200)
    assert np.all(np.abs(traj[-1, :, 2] - 119.0) < 3.0)
    # Near the optimum: 118 a at 2 a per control step is 59 steps.
    assert len(traj) - 1 < 80


def test_oracle_finds_the_way_around_an_rbc_direct_steering_cannot():
    # A wall of RBCs (padded radius 7 a) across the vessel, with a gap at 7 < y < 13.
    centres = [[0, 0, 30.0], [7, 0, 30.0], [-7, 0, 30.0], [0, -7, 30.0], [7, -7, 30], [-7, -7, 30]]
    scene = Scene(StraightVessel(14.0, 60.0), centres, [[0, 0, 1.0]] * 6, [1.5] * 6)
    physics = RobotParams(noise=False)
    start, target = np.array([[0.0, 0.0, 10.0]]), np.array([[0.0, 0.0, 50.0]])
    ori = np.array([[0.0, 0.0, 1.0]])
    direct = rollout(DirectSteering(physics), scene, start, ori, physics, VoxelSensor(), lambda p: target, 150)
    assert first_arrival(direct, target, 2.0)[0] < 0  # stuck behind the wall of RBCs
    oracle = OracleRoute(scene, np.concatenate([start, target]), 1, waypoint_spacing=None, resolution=0.5)
    assert not scene.blocked(oracle.route.samples).any()
    traj = rollout(DirectSteering(physics), scene, start, ori, physics, VoxelSensor(), oracle.targets, 150, done=oracle.at_end)
    assert oracle.at_end(traj[-1])[0]
    # Through the gap (7 < y < 13 at the wall's height), not through the RBCs.
    at_wall = traj[np.argmin(np.abs(traj[:, 0, 2] - 30.0)), 0]
    assert abs(at_wall[1]) > 6.0 or abs(at_wall[0]) > 9.0


def test_a_route_skips_a_waypoint_inside_an_rbc_instead_of_a_straight_line_through_it():
    # One RBC sits on the axis at z = 30; the preset path's waypoint there is inside it.
    scene = Scene(StraightVessel(14.0, 60.0), [[0.0, 0.0, 30.0]], [[0.0, 0.0, 1.0]], [1.5])
    waypoints = np.array([[0.0, 0.0, z] for z in (5.0, 15.0, 30.0, 45.0, 55.0)])
    assert scene.blocked(waypoints[2:3]).all()
    route = plan_route(scene, waypoints, resolution=1.0, margin=3.0)
    segments = np.concatenate([np.linspace(a, b, 25) for a, b in itertools.pairwise(route)])
    assert not scene.blocked(segments).any()  # no straight fallback through the RBC
    np.testing.assert_allclose(route[[0, -1]], waypoints[[0, -1]], atol=1.0)
    assert np.all(np.linalg.norm(np.diff(route, axis=0), axis=1) < 2.0)  # one connected route


def test_the_oracle_replans_from_where_a_robot_is_pushed():
    scene = Scene(StraightVessel(14.0, 80.0))
    route = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 78.0]])
    oracle = OracleRoute(scene, route, 1, waypoint_spacing=None, corridor=3.0)
    oracle.targets(np.array([[0.0, 0.0, 2.0]]))
    far = np.array([[9.0, 0.0, 20.0]])  # 9 a off the route
    target = oracle.targets(far)
    assert oracle.replans == 1 and oracle.detours[0] is not None
    assert np.linalg.norm(target - far) <= oracle.lookahead + 0.6


def test_flow_heading_makes_ground_velocity_point_at_the_target(rng):
    flow = np.array([80.0, 0.0, 0.0])
    d = rng.normal(size=(500, 3))
    h = flow_heading(d, flow, 100.0)
    np.testing.assert_allclose(np.linalg.norm(h, axis=1), 1.0)
    ground = 100.0 * h + flow
    cos = np.sum(ground * d, axis=1) / np.linalg.norm(ground, axis=1) / np.linalg.norm(d, axis=1)
    np.testing.assert_allclose(cos, 1.0, atol=1e-9)


def test_flow_remapping_verified_in_simulation():
    """Direct steering under a 0.8 v_sp flow arrives sooner with the remapped targets."""
    targets = np.array([[-30.0, 0, 0], [0, 30.0, 0], [30.0, 0, 0], [-30.0, 30.0, 0]])
    physics = RobotParams(noise=True, flow=(80.0, 0.0, 0.0))
    steps = {}
    for remap in (False, True):
        c = DirectSteering(physics)
        c = FlowRemapped(c, physics) if remap else c
        traj = rollout(
            c,
            Scene(FreeSpace()),
            np.zeros((4, 3)),
            np.tile([1.0, 0, 0], (4, 1)),
            physics,
            VoxelSensor(),
            lambda p: targets,
            300,
            seed=2,
        )
        steps[remap] = first_arrival(traj, targets, 2.0)
    assert np.all(steps[True] > 0)
    assert steps[True].sum() < steps[False].clip(0, None).sum() or np.any(steps[False] < 0)


def test_dtw_deviation_of_a_path_with_itself_is_zero_and_with_a_shifted_copy_the_shift():
    path = PatrolPath(30.0).sample(1.0)
    np.testing.assert_allclose(dtw_deviation(path, path), 0.0, atol=1e-12)
    line = np.stack([np.zeros(200), np.zeros(200), np.linspace(0, 100, 200)], axis=1)
    shift = np.array([3.0, -4.0, 0.0])  # perpendicular to the line: |shift| = 5
    np.testing.assert_allclose(dtw_deviation(line + shift, line), 5.0, atol=1e-9)


def test_progress_slope():
    t = np.linspace(0, 2, 50)
    assert progress_slope(t, 3.0 * t + 1.0) == pytest.approx(3.0)


def test_the_recovery_rule_sends_a_stuck_robot_on_a_detour_then_resumes():
    from microbot_rl.control.follower import Recovery

    rule = Recovery(window=5, min_progress=2.0, detour_distance=10.0, detour_steps=3, mode="random")
    follower = PathFollower(StraightPath([0, 0, 0.0], [0, 0, 100.0]), 15.0, 2, recovery=rule, scene=Scene(FreeSpace()))
    stuck = np.array([0.0, 0.0, 10.0])  # robot 0 never moves; robot 1 moves 2 a a step
    targets = [follower.targets(np.array([stuck, [0.0, 0.0, 10.0 + 2.0 * k]])) for k in range(20)]
    on_path = [abs(t[0][0]) + abs(t[0][1]) < 1e-9 for t in targets]
    first = on_path.index(False)
    assert first == rule.window  # a full window without progress, then the detour
    detour = targets[first][0]
    assert np.linalg.norm(detour - stuck) == pytest.approx(10.0)
    assert all(np.array_equal(t[0], detour) for t in targets[first : first + rule.detour_steps])
    assert on_path[first + rule.detour_steps]  # Algorithm 1 resumes after the detour
    # The next detour waits another full window; the progressing robot never detours.
    assert follower.detours == 2 and on_path.index(False, first + rule.detour_steps) >= (
        first + rule.detour_steps + rule.window
    )
    assert all(abs(t[1][0]) + abs(t[1][1]) < 1e-9 for t in targets)


# A wall of RBCs across the vessel (padded radius 7 a) with a gap at 7 < y < 13.
WALL = [[0, 0, 30.0], [7, 0, 30.0], [-7, 0, 30.0], [0, -7, 30.0], [7, -7, 30], [-7, -7, 30]]


def test_a_sensed_recovery_routes_stuck_robots_through_the_gap_they_can_sense():
    from microbot_rl.control.follower import Recovery

    scene = Scene(StraightVessel(14.0, 60.0), WALL, [[0, 0, 1.0]] * 6, [1.5] * 6)
    physics, n = RobotParams(noise=True), 8
    arrived = {}
    for mode in (None, "sensed"):
        rule = None if mode is None else Recovery(mode=mode, window=15)
        follower = PathFollower(StraightPath([0, 0, 1.0], [0, 0, 59.0]), 15.0, n, recovery=rule, scene=scene)
        traj = rollout(
            DirectSteering(physics),
            scene,
            np.tile([0, 0, 1.0], (n, 1)),
            np.tile([0, 0, 1.0], (n, 1)),
            physics,
            VoxelSensor(),
            follower.targets,
            150,
            seed=1,
            done=follower.at_end,
        )
        arrived[mode] = int(follower.at_end(traj[-1]).sum())
        if mode == "sensed":
            assert follower.planned_detours >= n  # every robot was routed, none sent at random
    assert arrived == {None: 0, "sensed": n}  # direct steering alone presses on the RBCs
    # The route: free, within the sensing range, and through the gap.
    follower = PathFollower(StraightPath([0, 0, 1.0], [0, 0, 59.0]), 15.0, 1, recovery=Recovery(mode="sensed"), scene=scene)
    here = np.array([0.0, 0.0, 22.0])
    route = follower._sensed_route(here, np.array([0.0, 0.0, 37.0]))
    assert not scene.blocked(route).any()
    assert np.linalg.norm(route - here, axis=1).max() <= 13.75 + 1e-9
    at_wall = route[np.argmin(np.abs(route[:, 2] - 30.0))]
    assert at_wall[1] > 6.0 and route[-1][2] > 33.0
    # A closed wall: nothing sensed is min_progress nearer the target, so there is no route.
    closed = [*WALL, [0, 7, 30.0], [7, 7, 30.0], [-7, 7, 30.0], [0, 12, 30.0]]
    shut = Scene(StraightVessel(14.0, 60.0), closed, [[0, 0, 1.0]] * 10, [1.5] * 10)
    follower = PathFollower(StraightPath([0, 0, 1.0], [0, 0, 59.0]), 15.0, 1, recovery=Recovery(mode="sensed"), scene=shut)
    at_cells = np.array([0.0, 0.0, 26.0])
    assert follower._sensed_route(at_cells, np.array([0.0, 0.0, 37.0])) is None


def test_a_robot_stuck_short_of_the_path_end_is_recovered_and_one_at_the_end_is_not():
    from microbot_rl.control.follower import Recovery

    rule = Recovery(window=5, min_progress=2.0, detour_steps=3, mode="random")
    follower = PathFollower(StraightPath([0, 0, 0.0], [0, 0, 20.0]), 15.0, 2, recovery=rule, scene=Scene(FreeSpace()))
    hold = np.array([12.0, 19.0])  # the robots come up the path and stop 8 a and 1 a short
    pos = [np.stack([np.zeros(2), np.zeros(2), np.minimum(2.0 * k, hold)], 1) for k in range(30)]
    targets = [follower.targets(p) for p in pos]
    assert follower.index.tolist() == [follower.finished_index] * 2
    held = [not np.allclose(t[0], [0.0, 0.0, 20.0]) for t in targets]
    assert any(held[10:]) and follower.detours >= 1  # robot 0 is sent on a detour
    assert all(np.allclose(t[1], [0.0, 0.0, 20.0]) for t in targets[10:])  # robot 1 arrived


def test_recovery_settings_out_of_range_name_their_config_key():
    from microbot_rl.control.follower import Recovery
    from microbot_rl.errors import ConfigError

    with pytest.raises(ConfigError, match=r"params\.recovery\.mode"):
        Recovery(mode="teleport")
    with pytest.raises(ConfigError, match=r"params\.recovery\.window"):
        Recovery(window=0)
    with pytest.raises(ConfigError, match=r"params\.recovery\.sensed_range"):
        Recovery(mode="sensed", sensed_range=-1.0)
    with pytest.raises(ValueError, match="needs the scene"):
        PathFollower(StraightPath([0, 0, 0.0], [0, 0, 20.0]), 15.0, 1, recovery=Recovery(mode="sensed"))
