"""The voxel sensor on hand-built scenes and against a brute-force reference."""

import numpy as np
import pytest

from microbot_rl import ConfigError, FreeSpace, Scene, StraightVessel, VoxelSensor, place_rbcs
from microbot_rl.world.flow import PoiseuilleTube
from microbot_rl.world.network import VesselNetwork, bifurcating_tree
from microbot_rl.world.rbc import rbcs_contain
from microbot_rl.world.rbc_motion import RBCMotionParams
from microbot_rl.world.rbc_packing import place_rbcs_packed
from microbot_rl.world.robot import RobotParams


def reference(sensor: VoxelSensor, scene: Scene, pos, ori) -> np.ndarray:
    pts = sensor.voxel_centres(pos, ori)
    blocked = rbcs_contain(scene.centres, scene.axes, scene.scales, pts, pad=1.0)
    return (blocked | scene.vessel.outside(pts, 1.0, 0.0)).astype(np.uint8)


def test_robot_near_a_wall_facing_it():
    scene = Scene(StraightVessel(50.0, 200.0))
    out = VoxelSensor(11, 2.5).sense(scene.arrays, [[45.0, 0.0, 100.0]], [[1.0, 0.0, 0.0]])[0]
    # Ahead along p, voxel i sits at x = 45 + 2.5 (i - 5): blocked once x > R - 1 = 49.
    np.testing.assert_array_equal(out[:, 5, 5], [0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1])
    assert out[:5].sum() == 0  # everything behind the robot is lumen
    assert out.dtype == np.uint8 and set(np.unique(out)) <= {0, 1}


def test_rbc_straight_ahead_and_to_the_q1_side():
    # An RBC facing the robot 10 a ahead: padded, it spans 8 < x < 12 on the axis.
    scene = Scene(FreeSpace(), [[10.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], [2.0])
    sensor = VoxelSensor(11, 2.5)
    out = sensor.sense(scene.arrays, [[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]])[0]
    np.testing.assert_array_equal(np.flatnonzero(out[:, 5, 5]), [9])
    # Turn the robot to face -y: q1 = e_z x (-e_y) = +e_x, so the RBC is now on axis 1.
    out = sensor.sense(scene.arrays, [[0.0, 0.0, 0.0]], [[0.0, -1.0, 0.0]])[0]
    assert out[5, 9, 5] == 1 and out[:, 5, 5].sum() == 0


@pytest.mark.parametrize("size, width", [(11, 2.5), (30, 1.0), (7, 3.0)])
def test_sensor_equals_brute_force_on_random_scenes(size, width, rng):
    scene = place_rbcs(StraightVessel(20.0, 80.0), 0.1, seed=int(rng.integers(1000)))
    pos = scene.vessel.sample_inside(rng, 64, 0.0)
    pos = pos[~scene.blocked(pos)][:16]
    ori = rng.normal(size=(len(pos), 3))
    ori[0] = [0.0, 0.0, 1.0]  # the pole
    sensor = VoxelSensor(size, width)
    got = sensor.sense(scene.arrays, pos, ori)
    assert got.shape == (len(pos), size, size, size)
    np.testing.assert_array_equal(got, reference(sensor, scene, pos, ori))
    assert 0 < got.mean() < 1


def test_sensor_equals_brute_force_in_a_network_and_off_the_grid(rng):
    scene = place_rbcs(bifurcating_tree(generations=2), 0.05, seed=int(rng.integers(1000)))
    low, high = scene.vessel.bounds()
    # Inside the lumen near the junction, and anywhere in (and past) the box: the grid's edge.
    pos = np.concatenate([scene.vessel.sample_inside(rng, 24, 0.0), rng.uniform(low - 30.0, high + 30.0, (24, 3))])
    ori = rng.normal(size=(len(pos), 3))
    sensor = VoxelSensor(11, 2.5)
    got = sensor.sense(scene.arrays, pos, ori)
    np.testing.assert_array_equal(got, reference(sensor, scene, pos, ori))
    assert 0 < got[:24].mean() < 1


def random_poses(scene: Scene, rng: np.random.Generator, n: int, wall_margin: float) -> tuple[np.ndarray, np.ndarray]:
    """``n`` unblocked robot centres in the lumen shrunk by ``wall_margin`` (negative: up to and
    past the padded wall, where the sensor sees the wall and the grid's edge) and random axes."""
    pos = scene.vessel.sample_inside(rng, 40 * n, wall_margin)
    pos = pos[~scene.blocked(pos)][:n]
    return pos, rng.normal(size=(len(pos), 3))


def test_sensor_equals_brute_force_at_high_rbc_fraction(rng):
    """A packed straight vessel at 20 % RBCs (most voxels near a cell surface) and random sensor
    lattices: every voxel equals the exact test, and so do random points."""
    scene = place_rbcs_packed(StraightVessel(12.0, 40.0), 0.20, seed=int(rng.integers(1000)))
    pos, ori = random_poses(scene, rng, 24, -1.0)
    assert len(pos) == 24
    for size, width in ((11, 2.5), (int(rng.integers(5, 16)), float(rng.uniform(0.3, 3.0)))):
        sensor = VoxelSensor(size, width)
        got = sensor.sense(scene.arrays, pos, ori)
        np.testing.assert_array_equal(got, reference(sensor, scene, pos, ori))
    pts = rng.uniform(*scene.vessel.bounds(), (50_000, 3))
    exact = rbcs_contain(scene.centres, scene.axes, scene.scales, pts, pad=1.0) | scene.vessel.outside(pts, 1.0, 0.0)
    np.testing.assert_array_equal(scene.blocked(pts), exact)
    inside = ~scene.vessel.outside(pts, 1.0, 0.0)
    assert 0.2 < scene.blocked(pts[inside]).mean() < 0.9  # the cells fill much of the lumen


def test_sensor_equals_brute_force_in_a_three_generation_network(rng):
    """A curved 3-generation tree with RBCs, robots anywhere in it (junctions, bends, next to the
    closed ends) and random sensor lattices, on the network's usual grid and a finer one."""
    tree = bifurcating_tree(
        generations=3, root_radius=20.0, min_radius=8.0, root_length=50.0, bend=0.15, bend_points=3, seed=1
    )
    scene = place_rbcs(tree, 0.05, seed=3, grid_fine=1.0)
    pos, ori = random_poses(scene, rng, 24, -1.0)
    for grid_fine in (1.0, 0.7):
        grid = Scene(tree, scene.centres, scene.axes, scene.scales, grid_fine=grid_fine)
        for size, width in ((11, 2.5), (int(rng.integers(5, 16)), float(rng.uniform(0.3, 3.0)))):
            sensor = VoxelSensor(size, width)
            got = sensor.sense(grid.arrays, pos, ori)
            np.testing.assert_array_equal(got, reference(sensor, scene, pos, ori))
            assert 0 < got.mean() < 1


def near_surfaces(scene: Scene, rng: np.random.Generator, n: int) -> np.ndarray:
    """Robot centres on and around the padded surfaces of random RBCs (inside them too)."""
    j = rng.integers(scene.n_rbc, size=n)
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return scene.centres[j] + direction * rng.uniform(0.0, 12.0, (n, 1)) * scene.scales[j, None] / 2.0


@pytest.mark.parametrize("vessel", [StraightVessel(12.0, 40.0), FreeSpace(extent=20.0)], ids=["straight", "free"])
def test_object_by_object_cube_equals_the_per_point_cube(vessel, rng):
    """The lattice rasteriser against the per-point path and brute force: robots next to and
    past the wall, on and inside RBC surfaces, at the pole, with random lattices."""
    if vessel.name == "free":
        centres = rng.uniform(-15.0, 15.0, (30, 3))
        scene = Scene(vessel, centres, rng.normal(size=(30, 3)), rng.uniform(1.5, 2.0, 30))  # overlaps allowed
        pos = np.concatenate([rng.uniform(-25.0, 25.0, (12, 3)), near_surfaces(scene, rng, 12)])
    else:
        scene = place_rbcs_packed(vessel, 0.20, seed=int(rng.integers(1000)))
        wall = vessel.sample_inside(rng, 12, -2.0)  # up to 2 a past the padded wall
        pos = np.concatenate([wall, near_surfaces(scene, rng, 12), [[0.0, 0.0, 20.0]]])
    ori = rng.normal(size=(len(pos), 3))
    ori[0] = [0.0, 0.0, -1.0]  # the pole
    for size, width in ((11, 2.5), (int(rng.integers(2, 16)), float(rng.uniform(0.3, 3.0)))):
        sensor = VoxelSensor(size, width)
        got = sensor.sense(scene.arrays, pos, ori)
        np.testing.assert_array_equal(got, sensor.sense_points(scene.arrays, pos, ori))
        np.testing.assert_array_equal(got, reference(sensor, scene, pos, ori))
        assert 0 < got.mean() < 1


def test_object_by_object_cube_after_rbcs_moved(rng):
    """Moved RBCs (the grids updated in place) are sensed where they are now."""
    scene = place_rbcs(StraightVessel(15.0, 60.0), 0.1, seed=int(rng.integers(1000)))
    scene.centres += rng.normal(0.0, 0.5, scene.centres.shape)
    scene.update_moved()
    pos = near_surfaces(scene, rng, 16)
    ori = rng.normal(size=(len(pos), 3))
    sensor = VoxelSensor(11, 2.5)
    np.testing.assert_array_equal(sensor.sense(scene.arrays, pos, ori), reference(sensor, scene, pos, ori))


@pytest.mark.parametrize("mode", ["brownian", "flow"])
def test_the_same_sensor_sees_moving_rbcs_where_they_are_now(mode, rng):
    """Monte Carlo moves (which write the moved RBCs' rows in place) and RBCs carried by the flow
    (fresh arrays each sweep): after every sweep the cube of one sensor, kept across the sweeps,
    equals the per-point path and brute force, and the RBCs it sees have moved."""
    placed = place_rbcs(StraightVessel(15.0, 60.0), 0.1, seed=int(rng.integers(1000)))
    t_c = RobotParams().t_c
    if mode == "brownian":
        params = RBCMotionParams(enabled=True, diffusion=2.0, rotational_diffusion=0.05, step=0.4, active_radius=1e6)
        scene, motion = params.start(placed, t_c)
    else:
        scene, motion = RBCMotionParams(enabled=True, mode="flow").start(placed, t_c, PoiseuilleTube(3.0, 15.0))
    sensor = VoxelSensor(11, 2.5)
    far = np.array([[0.0, 0.0, -1000.0]])  # a robot that blocks no move
    pos = near_surfaces(scene, rng, 16)
    ori = rng.normal(size=(len(pos), 3))
    first = sensor.sense(scene.arrays, pos, ori)
    for _ in range(4):
        for _ in range(3):
            motion.sweep(rng, far)
        got = sensor.sense(scene.arrays, pos, ori)
        np.testing.assert_array_equal(got, sensor.sense_points(scene.arrays, pos, ori))
        np.testing.assert_array_equal(got, reference(sensor, scene, pos, ori))
    assert np.linalg.norm(scene.centres - placed.centres, axis=1).max() > 0.5
    assert not np.array_equal(got, first)


def test_object_by_object_cube_at_network_junctions_and_tapers(rng):
    """Robots at and around junctions, past the walls and inside tapering pieces (whose round
    cone lies strictly between its bounding capsules): every voxel as the per-point path and
    brute force say."""
    tree = bifurcating_tree(generations=2, root_radius=16.0, min_radius=7.0, root_length=40.0, bend=0.1, bend_points=2, seed=2)
    taper = VesselNetwork([[0.0, 0.0, 0.0], [0.0, 0.0, 40.0], [25.0, 0.0, 60.0]], [(0, 1), (1, 2)], [[14.0, 8.0], [8.0, 4.0]])
    sensor = VoxelSensor(11, 2.5)
    for scene in (place_rbcs(tree, 0.05, seed=int(rng.integers(1000)), grid_fine=1.0), Scene(taper)):
        net = scene.vessel
        junctions = net.nodes[net.degree >= 2]
        pos = np.concatenate(
            [(junctions + rng.normal(0.0, 4.0, (8, len(junctions), 3))).reshape(-1, 3), net.sample_inside(rng, 12, -2.0)]
        )
        ori = rng.normal(size=(len(pos), 3))
        got = sensor.sense(scene.arrays, pos, ori)
        np.testing.assert_array_equal(got, sensor.sense_points(scene.arrays, pos, ori))
        np.testing.assert_array_equal(got, reference(sensor, scene, pos, ori))
        assert 0 < got.mean() < 1


def test_sensor_range_and_bad_config():
    assert VoxelSensor(11, 2.5).range == 27.5 and VoxelSensor(30, 1.0).range == 30.0
    with pytest.raises(ConfigError, match=r"sensor\.size"):
        VoxelSensor(0, 2.5)
    with pytest.raises(ConfigError, match=r"sensor\.voxel_width"):
        VoxelSensor(11, -1.0)


def test_network_rows_along_and_across_a_piece_axis(rng):
    """Rows of voxels exactly along a piece's axis (``q2 = e_z`` for ``p = e_x``) and exactly
    across it, in a tapering two-piece network with closed ends: the row arithmetic's parallel
    and perpendicular cases give the per-point cube and brute force's."""
    net = VesselNetwork([[0.0, 0.0, 0.0], [0.0, 0.0, 30.0], [0.0, 0.0, 50.0]], [(0, 1), (1, 2)], [[9.0, 6.0], 6.0])
    scene = Scene(net)
    z = rng.uniform(-3.0, 53.0, 24)
    xy = rng.uniform(-7.0, 7.0, (24, 2))
    xy[:6] = 0.0  # on the axis: the parallel rows pass exactly through it
    pos = np.column_stack([xy, z])
    ori = np.tile([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 0.0]], (6, 1))
    for size, width in ((11, 2.5), (8, 1.5)):
        sensor = VoxelSensor(size, width)
        got = sensor.sense(scene.arrays, pos, ori)
        np.testing.assert_array_equal(got, sensor.sense_points(scene.arrays, pos, ori))
        np.testing.assert_array_equal(got, reference(sensor, scene, pos, ori))
        assert 0 < got.mean() < 1
