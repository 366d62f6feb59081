"""RBCs carried by the blood flow (``world.rbc_motion.mode = flow``): they move at the Poiseuille
speed of their centre, re-enter at the inlet, split at junctions in the flow's proportions, never
overlap or leave the lumen, and the scene's incrementally updated grids answer like a rebuild."""

import math

import numpy as np
import pytest

from microbot_rl import ConfigError, CurvedVessel, Scene, StraightVessel, place_rbcs
from microbot_rl.world.flow import FlowParams, PoiseuilleTube, UniformFlow
from microbot_rl.world.network import bifurcating_tree
from microbot_rl.world.rbc import SCALE_MAX, bounding_radius
from microbot_rl.world.rbc_flow import RBCFlowMotion
from microbot_rl.world.rbc_motion import RBCMotionParams, fresh_copy
from microbot_rl.world.rbc_packing import place_rbcs_packed
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.simulator import Simulator
from microbot_rl.world.voxel_sensor import VoxelSensor
from tests.test_rbc_motion import assert_apart_and_inside

PHYSICS = RobotParams(noise=True)
FAR = np.array([[0.0, 0.0, -1000.0]])  # a robot that touches nothing
FLOW = RBCMotionParams(enabled=True, mode="flow")


@pytest.fixture(scope="module")
def tube():
    """R25 H150 at 6 %: a few dozen RBCs with room to flow."""
    return place_rbcs(StraightVessel(25, 150), 0.06, seed=3)


@pytest.fixture(scope="module")
def crowded():
    """R15 H60 at 12 %, as in tests/test_rbc_motion.py: RBCs close to each other and the wall."""
    return place_rbcs(StraightVessel(15, 60), 0.12, seed=7)


def small_tree(asymmetry: float = 1.0, seed: int = 0):
    return bifurcating_tree(
        generations=1,
        root_radius=20.0,
        min_radius=12.0,
        asymmetry=asymmetry,
        lengths=(50.0, 45.0),
        angle_jitter=0.0,
        seed=seed,
    )


@pytest.fixture(scope="module")
def branching():
    """A bifurcation (daughters 0.7 : 1 in radius, flows about 0.21 : 1) at 5 % with its flow."""
    scene = place_rbcs(small_tree(asymmetry=0.7), 0.05, seed=2)
    return scene, FlowParams(kind="poiseuille", mean_speed=1.0).field(scene.vessel, (0.0, 0.0, 0.0), PHYSICS.v_sp)


def profile_speed(centres: np.ndarray, mean: float, radius: float) -> np.ndarray:
    return 2.0 * mean * (1.0 - (centres[:, 0] ** 2 + centres[:, 1] ** 2) / radius**2)


def test_the_mean_axial_speed_of_the_rbcs_is_the_profile_at_their_radii(tube):
    """Over time, the mean axial speed of the RBCs that no other can touch (no other centre within
    twice the largest bounding radius) equals the mean of ``2 U (1 - r^2/R^2)`` over their radial
    positions; crowded ones only ever move slower (a jammed move is shortened or waits). Off the
    re-entries every RBC moves along the axis only."""
    mean, radius = 60.0, 25.0
    scene, motion = FLOW.start(tube, PHYSICS.t_c, PoiseuilleTube(mean, radius))
    reach = 2.0 * bounding_radius(SCALE_MAX, motion.delta)
    rng = np.random.default_rng(0)
    free, crowded = ([], []), ([], [])
    for _ in range(60):
        before = scene.centres.copy()
        motion.sweep(rng, FAR)
        through = scene.centres[:, 2] < before[:, 2]  # re-entered at the inlet
        gaps = np.linalg.norm(before[:, None] - before[None], axis=2) + np.diag(np.full(scene.n_rbc, np.inf))
        alone = gaps.min(axis=1) > reach
        dz = (scene.centres[:, 2] - before[:, 2]) / PHYSICS.t_c
        for group, rows in ((free, alone & ~through), (crowded, ~alone & ~through)):
            group[0].append(dz[rows])
            group[1].append(profile_speed(before[rows], mean, radius))
        np.testing.assert_array_equal(scene.centres[~through, :2], before[~through, :2])
    free, crowded = [tuple(np.concatenate(v) for v in g) for g in (free, crowded)]
    assert motion.reentered > 5 and len(free[0]) > 50 and len(crowded[0]) > 300
    assert free[0].mean() == pytest.approx(free[1].mean(), rel=0.03)  # the lattice rounds each step
    assert crowded[0].mean() <= crowded[1].mean() * 1.01
    lattice = 0.5 * motion.voxel / PHYSICS.t_c  # centres sit on the placement lattice
    assert np.all(np.concatenate([free[0], crowded[0]]) <= np.concatenate([free[1], crowded[1]]) + 2 * lattice + 1e-9)


def test_a_lone_rbc_moves_at_the_flow_speed_of_its_centre_and_re_enters_at_the_inlet():
    vessel = StraightVessel(15, 60)
    scene = Scene(vessel, [[4.0, 0.0, 20.0]], [[0.0, 0.0, 1.0]], [1.6])
    motion = RBCFlowMotion(scene, PoiseuilleTube(50.0, 15.0), PHYSICS.t_c)
    speed = 2 * 50.0 * (1 - (4.0 / 15.0) ** 2)
    travelled, z = 0.0, 20.0
    for _ in range(30):
        motion.sweep(np.random.default_rng(0), FAR)
        travelled += speed * PHYSICS.t_c
        if scene.centres[0, 2] < z:
            break
        # on the placement lattice, never more than half a voxel from the exact advection
        assert abs(scene.centres[0, 2] - (20.0 + travelled)) <= 0.5 * motion.voxel + 1e-9
        z = scene.centres[0, 2]
    assert motion.reentered == 1
    assert scene.centres[0, 2] < 10.0 and math.hypot(*scene.centres[0, :2]) < 15.0


@pytest.mark.parametrize("world", ["crowded", "branching"])
def test_rbcs_keep_their_number_never_overlap_and_stay_in_the_lumen(world, crowded, branching):
    """Exact checks after many steps with robots about: the placement's invariant on a fresh
    occupancy grid, and no robot inside an obstacle."""
    if world == "crowded":
        placed, field = crowded, PoiseuilleTube(100.0, 15.0)
    else:
        placed, field = branching
    scene, motion = FLOW.start(placed, PHYSICS.t_c, field)
    assert isinstance(motion, RBCFlowMotion) and scene is not placed
    sim = Simulator(scene, PHYSICS, n_robots=3, seed=1, motion=motion, flow=field)
    rng = np.random.default_rng(2)
    starts = scene.vessel.sample_inside(rng, 400, 2.0)
    sim.reset(starts[~scene.blocked(starts)][:3], rng.normal(size=(3, 3)))
    for k in range(80):
        sim.step(rng.uniform(-1, 1, (3, 2)))
        if k % 20 == 19:
            assert_apart_and_inside(scene)
            assert not scene.blocked(sim.pos).any()
    assert scene.n_rbc == placed.n_rbc
    assert motion.reentered > 0
    assert np.linalg.norm(scene.centres - placed.centres, axis=1).mean() > 5.0
    np.testing.assert_array_equal(
        placed.centres, place_rbcs(placed.vessel, placed.spec.rbc_fraction, placed.spec.seed).centres
    )


@pytest.mark.parametrize("world", ["tube", "branching"])
def test_incrementally_updated_grids_answer_like_a_rebuilt_scene(world, tube, branching):
    """``blocked`` and the sensor of the moving scene equal those of a scene built from scratch
    from the same RBC poses, bit for bit, at points everywhere and near every RBC."""
    if world == "tube":
        placed, field = tube, PoiseuilleTube(60.0, 25.0)
    else:
        placed, field = branching
    scene, motion = FLOW.start(placed, PHYSICS.t_c, field)
    rng = np.random.default_rng(4)
    sensor = VoxelSensor()
    for step in range(12):
        motion.sweep(rng, FAR)
        if step % 4 != 3:
            continue
        rebuilt = Scene(scene.vessel, scene.centres, scene.axes, scene.scales)
        probe = np.concatenate(
            [
                scene.vessel.sample_inside(rng, 40_000, -2.0),
                (scene.centres[:, None, :] + rng.normal(0.0, 5.0, (scene.n_rbc, 200, 3))).reshape(-1, 3),
            ]
        )
        np.testing.assert_array_equal(scene.blocked(probe), rebuilt.blocked(probe))
        n = min(16, scene.n_rbc)
        pos = scene.centres[:n] + rng.normal(0.0, 6.0, (n, 3))
        ori = rng.normal(size=(n, 3))
        np.testing.assert_array_equal(sensor.sense(scene.arrays, pos, ori), sensor.sense(rebuilt.arrays, pos, ori))


def test_the_same_seed_gives_the_same_motion(crowded):
    field = PoiseuilleTube(100.0, 15.0)
    runs = []
    for _ in range(2):
        scene, motion = FLOW.start(crowded, PHYSICS.t_c, field)
        rng = np.random.default_rng(9)
        for _ in range(20):
            motion.sweep(rng, FAR)
        runs.append(scene.centres.copy())
    np.testing.assert_array_equal(*runs)


@pytest.mark.slow
def test_rbcs_split_at_a_bifurcation_in_proportion_to_the_flows(branching):
    """The flux-weighted rule: over a long run the fraction of RBCs entering each daughter is its
    fraction of the parent's flow. Each crossing's daughter is drawn independently in those
    proportions and kept until the RBC has crossed, so the count entering the smaller daughter is
    binomial unless blocking selects among the draws; 4 standard deviations allow for the
    correlation of crossings that wait on each other. The model leaves out the Zweifach-Fung
    effect (plasma skimming: a daughter with a small share of the flow draws from the parent's
    RBC-poor wall layer and receives fewer RBCs than its share), so its physical expectation is
    the flow split itself."""
    placed, field = branching
    scene, motion = FLOW.start(placed, PHYSICS.t_c, field)
    rng = np.random.default_rng(5)
    for _ in range(3000):
        motion.sweep(rng, FAR)
        if motion.entered[1:].sum() >= 400:
            break
    edges = scene.vessel.edges
    daughters = np.flatnonzero(edges[:, 0] == edges[0, 1])
    flows = field.edge_flow[daughters]
    small = int(np.argmin(flows))
    share = flows[small] / flows.sum()
    entered = motion.entered[daughters]
    n = entered.sum()
    assert n >= 400 and 0.1 < share < 0.4  # enough crossings; the daughters really differ
    assert abs(entered[small] / n - share) < 4.0 * math.sqrt(share * (1 - share) / n), (entered, share)
    assert_apart_and_inside(scene)


TREES = {
    # generations: the tree, its packing seed, warm-up and measured control steps
    2: (dict(generations=2, root_radius=20.0, lengths=(50.0, 45.0, 40.0)), 4, 40, 240),
    3: (dict(generations=3, root_radius=25.0, lengths=(40.0, 32.0, 26.0, 20.0)), 4, 100, 1200),
}


@pytest.mark.parametrize("generations", [2, pytest.param(3, marks=pytest.mark.slow)])
def test_the_rbc_flux_through_a_tree_is_conserved_and_never_jams(generations):
    """A tree at 10 % (packed; radii by Murray's law down to 12 a) after a warm-up: over the window
    the RBCs on every edge change by exactly those that entered it minus those that left it (into
    its daughters, or through its outlet and back in at the root inlet, so the root's inflow is the
    outlets' outflow), every RBC passes through the tree, the flux stays steady (the second half's
    re-entries equal the first half's within 4 Poisson standard deviations: no growing jam), every
    leaf passes RBCs in both halves, and hardly any RBC is stalled (moved under 0.5 a in 20 steps)
    at any time."""
    shape, seed, warm_up, steps = TREES[generations]
    tree = bifurcating_tree(**shape, min_radius=12.0, angle_jitter=0.0, seed=0)
    placed = place_rbcs_packed(tree, 0.10, seed=seed)
    field = FlowParams(kind="poiseuille", mean_speed=1.0).field(tree, (0.0, 0.0, 0.0), PHYSICS.v_sp)
    scene, motion = FLOW.start(placed, PHYSICS.t_c, field)
    edge_of_piece = motion.segments.pieces[:, 14].astype(int)  # the piece table's edge column
    rng = np.random.default_rng(3)

    def on_edges() -> np.ndarray:
        return np.bincount(edge_of_piece[motion.piece], minlength=len(tree.edges))

    for _ in range(warm_up):
        motion.sweep(rng, FAR)
    start_counts, start_entered, start_exits = on_edges(), motion.entered, motion.reentered
    history, stalled = [scene.centres.copy()], []
    for k in range(steps):
        motion.sweep(rng, FAR)
        history.append(scene.centres.copy())
        if k == steps // 2 - 1:
            half_entered, half_exits = motion.entered, motion.reentered
        if k % 20 == 19:
            stalled.append(int((np.linalg.norm(history[-1] - history[-21], axis=1) < 0.5).sum()))
    entered, change = motion.entered - start_entered, on_edges() - start_counts
    through = motion.reentered - start_exits
    outlets = np.isin(tree.edges[:, 1], tree.outlets)
    assert outlets.sum() == 2**generations and entered[0] == through  # all re-enter through the root
    for e in np.flatnonzero(~outlets):  # left into its daughters
        assert change[e] == entered[e] - entered[tree.edges[:, 0] == tree.edges[e, 1]].sum(), e
    assert (entered - change)[outlets].sum() == through  # what left through the outlets came back
    assert through >= scene.n_rbc  # every RBC passes through the tree
    first, second = half_exits - start_exits, motion.reentered - half_exits
    assert abs(second - first) < 4.0 * math.sqrt(first + second), (first, second)
    assert np.all((half_entered - start_entered)[outlets] > 0) and np.all((motion.entered - half_entered)[outlets] > 0)
    assert max(stalled) <= max(2, scene.n_rbc // 20), stalled
    assert_apart_and_inside(scene)


def test_a_flow_motion_without_a_poiseuille_flow_or_vessel_is_refused(crowded):
    with pytest.raises(ConfigError, match=r"world\.flow\.kind"):
        FLOW.start(crowded, PHYSICS.t_c, UniformFlow((0.0, 0.0, 50.0)))
    with pytest.raises(ConfigError, match=r"world\.flow\.kind"):
        FLOW.start(crowded, PHYSICS.t_c, None)
    with pytest.raises(ConfigError, match=r"world\.flow\.kind"):
        FLOW.check_flow(FlowParams())
    FLOW.check_flow(FlowParams(kind="poiseuille", mean_speed=0.5))
    with pytest.raises(ConfigError, match=r"world\.rbc_motion\.mode"):
        RBCFlowMotion(place_rbcs(CurvedVessel(length=100.0), 0.02, seed=1), UniformFlow(), PHYSICS.t_c)
    with pytest.raises(ConfigError, match=r"world\.rbc_motion\.mode"):
        RBCMotionParams(enabled=True, mode="drift")


def test_moving_scenes_leave_the_placed_map_as_it_was(tube):
    placed = tube.centres.copy(), tube.arrays.fine_state.copy()
    scene, motion = FLOW.start(tube, PHYSICS.t_c, PoiseuilleTube(60.0, 25.0))
    for _ in range(5):
        motion.sweep(np.random.default_rng(0), FAR)
    assert not np.array_equal(scene.centres, placed[0])
    np.testing.assert_array_equal(tube.centres, placed[0])
    np.testing.assert_array_equal(tube.arrays.fine_state, placed[1])
    assert fresh_copy(tube).arrays.fine_state is not tube.arrays.fine_state
