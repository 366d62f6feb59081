"""The voxel sensor on hand-built scenes and against a brute-force reference."""

import numpy as np
import pytest

from microbot_rl import ConfigError, FreeSpace, Scene, StraightVessel, VoxelSensor, place_rbcs
from microbot_rl.world.network import bifurcating_tree
from microbot_rl.world.rbc import rbcs_contain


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


def test_sensor_range_and_bad_config():
    assert VoxelSensor(11, 2.5).range == 27.5 and VoxelSensor(30, 1.0).range == 30.0
    with pytest.raises(ConfigError, match=r"sensor\.size"):
        VoxelSensor(0, 2.5)
    with pytest.raises(ConfigError, match=r"sensor\.voxel_width"):
        VoxelSensor(11, -1.0)
