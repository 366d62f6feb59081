"""Moving red blood cells (``world.rbc_motion``): the no-overlap invariant holds while they move,
every episode and rollout starts from the placed map, and still RBCs change nothing."""

import importlib
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest
from hydra.utils import instantiate

from microbot_rl import ConfigError, StraightVessel, place_rbcs
from microbot_rl.control.baselines import DirectSteering
from microbot_rl.control.rollout import rollout
from microbot_rl.nav.env import MicrobotNavEnv
from microbot_rl.nav.task import ReachTarget
from microbot_rl.world.rbc import rbcs_contain
from microbot_rl.world.rbc_motion import STILL, RBCMotionParams
from microbot_rl.world.rbc_placement import OccupancyGrid
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.simulator import Simulator
from microbot_rl.world.voxel_sensor import VoxelSensor
from tests.helpers import compose_cfg
from tests.test_world import exact_blocked, points_in_rbcs

#: RBCs that move a lot (about one trial move per RBC every two control steps), so a short
#: rollout tests many accepted moves.
FAST = RBCMotionParams(enabled=True, diffusion=2.0, rotational_diffusion=0.05, step=0.4, active_radius=1e6)
PHYSICS = RobotParams(noise=True)


@pytest.fixture(scope="module")
def crowded():
    """R15 H60 at 12 %: RBCs close to each other and to the wall."""
    return place_rbcs(StraightVessel(15, 60), 0.12, seed=7)


def assert_apart_and_inside(scene) -> None:
    """The placement invariant (:mod:`microbot_rl.world.rbc_placement`): rasterised
    conservatively, no RBC overlaps another and every RBC lies in the lumen; checked on a fresh
    grid, then on points sampled in every RBC."""
    grid = OccupancyGrid(scene.vessel, scene.spec.placement_voxel)
    rbcs = list(zip(scene.centres, scene.axes, scene.scales, strict=True))
    for c, a, s in rbcs:
        grid.mark(c, a, s)
    for j, (c, a, s) in enumerate(rbcs):
        grid.clear(c, a, s)
        assert grid.fits(c, a, s), f"RBC {j} overlaps another RBC or the wall"
        grid.mark(c, a, s)
    rng = np.random.default_rng(0)
    pts, owner = points_in_rbcs(scene, 100, rng)
    for j in range(scene.n_rbc):
        others = np.delete(np.arange(scene.n_rbc), j)
        assert not rbcs_contain(
            scene.centres[others], scene.axes[others], scene.scales[others], pts[owner == j], pad=0.0
        ).any()
    assert not scene.vessel.outside(pts, wall_pad=0.0, end_pad=0.0).any()


class CheckedSimulator(Simulator):
    """The rollout's simulator, checking the invariant and the robots every 10 steps."""

    seen: ClassVar[list] = []

    def step(self, actions):
        collided = super().step(actions)
        self._steps = getattr(self, "_steps", 0) + 1
        if self._steps % 10 == 0:
            assert_apart_and_inside(self.scene)
            assert not self.scene.blocked(self.pos).any(), "a robot is inside an obstacle"
        CheckedSimulator.seen.append(self)
        return collided


def axis_rollout(scene, motion=STILL, seed=3, steps=60):
    n = 6
    rng = np.random.default_rng(seed)
    starts = scene.vessel.sample_inside(rng, 400, 2.0)
    starts = starts[~scene.blocked(starts) & (starts[:, 2] < 15)][:n]
    top = np.array([0.0, 0.0, scene.vessel.length - 2.0])
    return rollout(
        DirectSteering(PHYSICS),
        scene,
        starts,
        np.tile([0.0, 0.0, 1.0], (n, 1)),
        PHYSICS,
        VoxelSensor(),
        lambda pos: np.tile(top, (len(pos), 1)),
        steps,
        seed=seed,
        rbc_motion=motion,
    )


def test_moving_rbcs_stay_apart_inside_the_lumen_and_off_the_robots_over_a_rollout(crowded, monkeypatch):
    placed_centres = crowded.centres.copy()
    placed_state = crowded.arrays.fine_state.copy()
    CheckedSimulator.seen = []
    # (the package binds the name rollout to the function: the module is fetched by path)
    monkeypatch.setattr(importlib.import_module("microbot_rl.control.rollout"), "Simulator", CheckedSimulator)
    axis_rollout(crowded, FAST, steps=60)
    moving = CheckedSimulator.seen[-1].scene
    assert moving is not crowded
    moved = np.linalg.norm(moving.centres - placed_centres, axis=1)
    assert (moved > 0.3).mean() > 0.5, "the RBCs barely moved"
    assert_apart_and_inside(moving)
    # The grids, updated in place move by move, answer like the exact test.
    probe = moving.vessel.sample_inside(np.random.default_rng(1), 60_000, -2.0)
    np.testing.assert_array_equal(moving.blocked(probe), exact_blocked(moving, probe))
    # The placed map is untouched.
    assert np.array_equal(crowded.centres, placed_centres)
    assert np.array_equal(crowded.arrays.fine_state, placed_state)


def test_each_rollout_starts_from_the_placed_map(crowded):
    first, again = axis_rollout(crowded, FAST), axis_rollout(crowded, FAST)
    np.testing.assert_array_equal(first, again)  # nothing the first rollout moved leaked
    assert not np.array_equal(first, axis_rollout(crowded, STILL))


def test_still_rbcs_give_the_trajectories_of_the_rollout_without_motion(crowded):
    """Default off is bit for bit the lockstep loop as it was before RBCs could move."""
    n, seed, steps = 6, 3, 60
    rng = np.random.default_rng(seed)
    starts = crowded.vessel.sample_inside(rng, 400, 2.0)
    starts = starts[~crowded.blocked(starts) & (starts[:, 2] < 15)][:n]
    top = np.array([0.0, 0.0, crowded.vessel.length - 2.0])
    sim = Simulator(crowded, PHYSICS, n_robots=n, seed=seed)
    sim.reset(starts, np.tile([0.0, 0.0, 1.0], (n, 1)))
    before = [sim.pos.copy()]
    steer = DirectSteering(PHYSICS)
    for _ in range(steps):
        sim.step(steer.act(sim.pos, sim.ori, None, np.tile(top, (n, 1))))
        before.append(sim.pos.copy())
    np.testing.assert_array_equal(axis_rollout(crowded, STILL, seed, steps), np.array(before))
    np.testing.assert_array_equal(axis_rollout(crowded, RBCMotionParams(), seed, steps), np.array(before))


def episode(env, seed: int, steps: int = 25) -> np.ndarray:
    obs, _ = env.reset(seed=seed)
    out = [obs["achieved_goal"].copy()]
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        obs, *_ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        out.append(obs["achieved_goal"].copy())
    return np.array(out)


def test_every_episode_starts_from_the_placed_map(crowded):
    env = MicrobotNavEnv([crowded], physics=PHYSICS, task=ReachTarget(3.0, 2.0, 20.0), rbc_motion=FAST)
    placed = crowded.centres.copy()
    first = episode(env, seed=5)
    assert env._sim.scene is not crowded
    assert np.linalg.norm(env._sim.scene.centres - placed, axis=1).max() > 0.3
    env.reset(seed=6)
    np.testing.assert_array_equal(env._sim.scene.centres, placed)
    assert np.array_equal(crowded.centres, placed)
    np.testing.assert_array_equal(episode(env, seed=5), first)  # the same episode again


def test_still_rbcs_leave_the_env_as_it_was(crowded):
    """Default off: the env steps the placed scene itself, with no motion and no copy."""
    still = MicrobotNavEnv([crowded], physics=PHYSICS, task=ReachTarget(3.0, 2.0, 20.0))
    off = MicrobotNavEnv(
        [crowded], physics=PHYSICS, task=ReachTarget(3.0, 2.0, 20.0), rbc_motion=RBCMotionParams(diffusion=5.0)
    )
    a = episode(still, 4)
    assert still._sim.scene is crowded and still._sim.motion is None
    np.testing.assert_array_equal(a, episode(off, 4))


def test_moving_rbcs_diffuse_at_the_configured_rate():
    """Cells spread with <|dr|^2> = 6 D t times the fraction of trial moves accepted (the wall
    and the neighbours reject some): 16 RBCs, 20 independent runs from the placed map."""
    scene = place_rbcs(StraightVessel(30, 150), 0.02, seed=3)
    motion = RBCMotionParams(enabled=True, diffusion=1.0, step=1.0, active_radius=1e6)
    far = np.array([[0.0, 0.0, -500.0]])  # a robot that touches nothing
    steps, squared, accepted = 150, [], 0
    for run in range(20):
        moving, mc = motion.start(scene, PHYSICS.t_c)
        rng = np.random.default_rng(run)
        accepted += sum(mc.sweep(rng, far) for _ in range(steps))
        squared.append(np.sum((moving.centres - scene.centres) ** 2, axis=1))
    trials = motion.move_rate(PHYSICS.t_c) * scene.n_rbc * steps * 20
    acceptance = accepted / trials
    msd = np.mean(np.concatenate(squared))
    expected = 6 * motion.diffusion * steps * PHYSICS.t_c * acceptance
    assert acceptance > 0.5 and 0.8 * expected < msd < 1.2 * expected, (msd, expected)


def test_rbcs_beyond_the_active_radius_stay_put(crowded):
    motion = RBCMotionParams(enabled=True, diffusion=2.0, step=0.4, active_radius=10.0)
    moving, mc = motion.start(crowded, PHYSICS.t_c)
    robot = np.array([[0.0, 0.0, 8.0]])
    rng = np.random.default_rng(0)
    for _ in range(40):
        mc.sweep(rng, robot)
    moved = np.linalg.norm(moving.centres - crowded.centres, axis=1) > 0
    far = np.linalg.norm(crowded.centres - robot, axis=1) > 10.0  # never eligible, so never moved
    assert moved.any() and not moved[far].any()


@pytest.mark.parametrize("key, value", [("step", 0.0), ("diffusion", -1.0), ("enabled", "yes"), ("active_radius", -2.0)])
def test_a_bad_rbc_motion_value_names_its_key(key, value):
    with pytest.raises(ConfigError, match=rf"world\.rbc_motion\.{key} = "):
        RBCMotionParams(**{key: value})


def test_a_step_too_small_for_the_diffusion_is_refused(crowded):
    with pytest.raises(ConfigError, match=r"world\.rbc_motion\.step"):
        RBCMotionParams(enabled=True, diffusion=10.0, step=0.1).start(crowded, PHYSICS.t_c)


def test_training_and_figures_take_world_rbc_motion(tmp_path: Path):
    cfg = compose_cfg("train", tmp_path, ["experiment=vessels"])
    assert instantiate(cfg.env.rbc_motion) == STILL
    cfg = compose_cfg("train", tmp_path, ["experiment=vessels", "world/rbc_motion=brownian"])
    motion = instantiate(cfg.env.rbc_motion)
    assert motion.enabled and motion == RBCMotionParams(enabled=True)
    cfg = compose_cfg("reproduce", tmp_path, ["figure=fig3", "world.rbc_motion.step=0.3"])
    assert instantiate(cfg.world.rbc_motion) == RBCMotionParams(step=0.3)
