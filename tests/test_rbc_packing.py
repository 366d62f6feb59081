"""Packed RBC placement (world.placement=packed): physiological hematocrit without overlaps."""

import math

import numpy as np
import pytest

from microbot_rl import ConfigError, CurvedVessel, PlacementError, Scene, StraightVessel, WorldSpec, make_scene, place_rbcs
from microbot_rl.world.network import bifurcating_tree, network_world
from microbot_rl.world.rbc import SCALE_MIN, random_axes, rbc_volume
from microbot_rl.world.rbc_motion import RBCMotion
from microbot_rl.world.rbc_packing import (
    ALL_COLUMNS,
    WALL,
    Z_RUN,
    _fits_grown,
    _grow,
    _retrace,
    _visit,
    blocked_labels,
    blocked_wall_labels,
    overlapping_pairs,
    pack_rbc_arrays,
    place_rbcs_packed,
    unblocked_labels,
    wall_labels,
)
from microbot_rl.world.rbc_placement import OccupancyGrid, draw_scales
from microbot_rl.world.vessel import Vessel
from tests.helpers import compose_cfg


class YVessel(Vessel):
    """A bifurcation known only through the generic API (no compiled kind): a parent tube of
    radius ``r0`` along z from 0 to ``h``, two children of Murray radius ``r0 / 2^(1/3)``
    leaving its end at +-``angle`` in the xz plane, each of length ``h``; lumen = the union of
    the three capsules, clipped to the parent's inlet plane ``z >= 0``."""

    kind = -1
    name = "test_y"

    def __init__(self, r0: float = 25.0, h: float = 100.0, angle: float = 0.5) -> None:
        self.r0, self.h, self.angle = r0, h, angle
        self.r1 = r0 / 2 ** (1 / 3)
        top = np.array([0.0, 0.0, h])
        self.segments = [(np.zeros(3), top, r0)] + [
            (top, top + h * np.array([math.sin(a), 0.0, math.cos(a)]), self.r1) for a in (angle, -angle)
        ]

    @property
    def params(self) -> np.ndarray:
        return np.zeros(1)

    def _depth(self, pts: np.ndarray) -> np.ndarray:
        """Signed distance inside the lumen (> 0 inside), exact for the union of capsules."""
        best = np.full(len(pts), -np.inf)
        for p, q, r in self.segments:
            u = q - p
            t = np.clip((pts - p) @ u / (u @ u), 0.0, 1.0)
            best = np.maximum(best, r - np.linalg.norm(pts - p - t[:, None] * u, axis=1))
        return np.minimum(best, pts[:, 2])

    def outside(self, points: np.ndarray, wall_pad: float = 1.0, end_pad: float = 0.0) -> np.ndarray:
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        return (self._depth(pts) < max(wall_pad, end_pad)).reshape(np.shape(points)[:-1])

    def volume(self) -> float:
        rng = np.random.default_rng(0)
        low, high = self.bounds()
        pts = rng.uniform(low, high, (400_000, 3))
        return float(np.prod(high - low) * np.mean(self._depth(pts) > 0))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        ends = np.array([q for _, q, _ in self.segments])
        return np.array([ends[:, 0].min() - self.r0, -self.r0, 0.0]), np.array(
            [ends[:, 0].max() + self.r0, self.r0, ends[:, 2].max() + self.r0]
        )

    def to_dict(self) -> dict:
        return {"type": self.name, "r0": self.r0, "h": self.h, "angle": self.angle}

    def label(self) -> str:
        return f"Y{self.r0:g}"


def in_rbc(pts: np.ndarray, centre: np.ndarray, axis: np.ndarray, scale: float) -> np.ndarray:
    """The unpadded shape (rbc.py's rule, written again in numpy): ``rho < 4 s`` and
    ``|h| < 0.5 s + 0.2 rho``."""
    d = pts - centre
    h = d @ axis
    rho = np.sqrt(np.maximum((d * d).sum(axis=1) - h * h, 0.0))
    return (rho < 4 * scale) & (np.abs(h) < 0.5 * scale + 0.2 * rho)


def assert_no_overlap(vessel: Vessel, centres, axes, scales, rng, per_rbc: int = 60, grid_replay: bool = True) -> None:
    """No RBC overlaps another or crosses the wall: (1) pairwise, the placement's own test (the
    conservative rasters of every pair share no voxel); (2) the occupancy grid rebuilt from
    scratch accepts every RBC in turn (what RBCMotion starts from); (3) brute force: points
    drawn inside each RBC lie in no other RBC and inside the lumen."""
    assert len(overlapping_pairs(vessel, centres, axes, scales)) == 0
    if grid_replay:
        grid = OccupancyGrid(vessel, 0.4)
        for c, a, s in zip(centres, axes, scales, strict=True):
            assert grid.fits(c, a, s)
            grid.mark(c, a, s)
    pts, owner = [], []
    for j, (c, a, s) in enumerate(zip(centres, axes, scales, strict=True)):
        cand = c + rng.uniform(-4 * s, 4 * s, size=(per_rbc * 10, 3))
        cand = cand[in_rbc(cand, c, a, s)][:per_rbc]
        pts.append(cand)
        owner.append(np.full(len(cand), j))
    pts, owner = np.concatenate(pts), np.concatenate(owner)
    assert len(pts) > 0.9 * per_rbc * len(scales)
    for j, (c, a, s) in enumerate(zip(centres, axes, scales, strict=True)):
        near = np.linalg.norm(pts - c, axis=1) < 4.2 * s
        hit = in_rbc(pts[near], c, a, s) & (owner[near] != j)
        assert not hit.any(), f"RBC {j} overlaps RBC {owner[near][hit][0]}"
    assert not vessel.outside(pts, wall_pad=0.0, end_pad=0.0).any()


def assert_fraction_met(vessel: Vessel, scales: np.ndarray, fraction: float) -> None:
    """Within half the smallest RBC's volume of the request."""
    achieved = float(np.sum(rbc_volume(scales)) / vessel.volume())
    assert abs(achieved - fraction) <= 0.5 * rbc_volume(SCALE_MIN) / vessel.volume() + 1e-12


@pytest.mark.parametrize(
    "radius, length, fraction, seed",
    [
        pytest.param(12, 100, 0.10, 0, marks=pytest.mark.slow, id="R12_f10_s0"),
        pytest.param(12, 100, 0.10, 3, id="R12_f10_s3"),
        # a tube shorter than its diameter (R25 H30) jams near 23 % on seed 0: its closed ends cage
        # the last RBCs (docs/networks.md, known limits); 60 a of length reaches 25 %
        pytest.param(25, 60, 0.25, 0, marks=pytest.mark.slow, id="R25_f25"),
    ],
)
def test_packed_reaches_hematocrit_without_overlap(radius, length, fraction, seed, rng):
    vessel = StraightVessel(radius, length)
    scene = place_rbcs_packed(vessel, fraction, seed)
    assert scene.spec == WorldSpec(vessel, fraction, seed, placement="packed")
    assert np.all((scene.scales >= 1.5) & (scene.scales <= 2.0))
    assert_fraction_met(vessel, scene.scales, fraction)
    assert_no_overlap(vessel, scene.centres, scene.axes, scene.scales, rng)


def test_packed_fills_a_curved_vessel(rng):
    vessel = CurvedVessel(amplitude=15.0, length=40.0)
    scene = place_rbcs_packed(vessel, 0.20, seed=2)
    assert_fraction_met(vessel, scene.scales, 0.20)
    assert_no_overlap(vessel, scene.centres, scene.axes, scene.scales, rng)


@pytest.mark.slow
def test_packed_works_on_any_vessel_through_its_generic_api(rng):
    """A bifurcation the compiled kernels know nothing about (kind -1): the packing reads it only
    through outside, sample_inside, volume and bounds."""
    vessel = YVessel(r0=20.0, h=40.0)
    packed = pack_rbc_arrays(vessel, 0.20, seed=1)
    assert_fraction_met(vessel, packed.scales, 0.20)
    assert_no_overlap(vessel, packed.centres, packed.axes, packed.scales, rng, grid_replay=False)
    # RBCs sit in both children, not only in the parent.
    assert np.sum(packed.centres[:, 0] > 15) > 2 and np.sum(packed.centres[:, 0] < -15) > 2


def test_packing_is_deterministic_for_a_seed_with_the_sequential_sizes():
    vessel = StraightVessel(12.0, 60.0)
    a = pack_rbc_arrays(vessel, 0.1, seed=5)
    b = pack_rbc_arrays(vessel, 0.1, seed=5)
    c = pack_rbc_arrays(vessel, 0.1, seed=6)
    for x, y in ((a.centres, b.centres), (a.axes, b.axes), (a.scales, b.scales)):
        assert np.array_equal(x, y)
    assert not np.array_equal(a.centres[: len(c.centres)], c.centres[: len(a.centres)])
    # the same scales the sequential placement draws for the seed
    np.testing.assert_array_equal(a.scales, draw_scales(np.random.default_rng(5), 0.1 * vessel.volume()))


def test_sequential_stays_the_default_with_the_same_names_and_maps(tmp_path):
    vessel = StraightVessel(25.0, 60.0)
    spec = WorldSpec(vessel, 0.05, 3)
    assert spec.placement == "sequential" and "placement" not in spec.to_dict()
    assert spec == WorldSpec(vessel, 0.05, 3, placement="sequential")
    assert spec.name == WorldSpec(vessel, 0.05, 3, placement="sequential").name
    seq = make_scene(spec)
    ref = place_rbcs(vessel, 0.05, seed=3)
    assert np.array_equal(seq.centres, ref.centres) and np.array_equal(seq.scales, ref.scales)
    packed_spec = spec.replace(placement="packed")
    assert packed_spec.name != spec.name and packed_spec.to_dict()["placement"] == "packed"
    assert "placement='packed'" in repr(packed_spec) and "placement=" not in repr(spec)
    packed = make_scene(packed_spec, tmp_path)
    ref = place_rbcs_packed(vessel, 0.05, seed=3)
    assert np.array_equal(packed.centres, ref.centres) and not np.array_equal(packed.centres[:3], seq.centres[:3])
    back = Scene.load(tmp_path / f"{packed_spec.name}.npz")
    assert back.spec == packed_spec and WorldSpec.from_dict(packed_spec.to_dict()) == packed_spec


@pytest.mark.parametrize(
    "make, field, words",
    [
        (lambda: WorldSpec(StraightVessel(50, 100), 0.4, 0, placement="packed"), "world.rbc_fraction", "packed"),
        (lambda: place_rbcs_packed(StraightVessel(50, 100), 0.5, 0), "world.rbc_fraction", "packed"),
        (lambda: WorldSpec(StraightVessel(50, 100), 0.3, 0), "world.rbc_fraction", "world.placement=packed reaches it"),
        (lambda: WorldSpec(StraightVessel(50, 100), 0.1, 0, placement="lattice"), "world.placement", "sequential or packed"),
    ],
    ids=["packed_above_ceiling", "packed_half", "sequential_above_ceiling", "unknown_method"],
)
def test_an_impossible_request_is_a_config_error_before_work(make, field, words):
    with pytest.raises(ConfigError) as e:
        make()
    assert e.value.field == field and words in str(e.value)


def test_a_jammed_growth_names_the_fraction_it_reached():
    with pytest.raises(PlacementError, match=r"world\.rbc_fraction = 0\.3 cannot be reached.*world\.rbc_fraction <= 0\.\d+"):
        place_rbcs_packed(StraightVessel(12.0, 40.0), 0.3, seed=0, max_sweeps=20)


@pytest.mark.slow
def test_a_growth_that_jams_within_half_an_rbc_of_the_request_is_kept(rng, tmp_path):
    """The network figure's tree of seed 3004 at 20 %: its last RBCs jam a few percent short of
    their drawn scale, at a fraction already within half an RBC of the request."""
    tree = dict(compose_cfg("reproduce", tmp_path, ["figure=fig_network"]).params.tree)
    vessel = bifurcating_tree(seed=3004, **tree)
    scene = place_rbcs_packed(vessel, 0.20, 3004)
    assert scene.scales.min() >= SCALE_MIN
    assert_fraction_met(vessel, scene.scales, 0.20)
    assert_no_overlap(vessel, scene.centres, scene.axes, scene.scales, rng)


def test_moving_rbcs_keep_a_packed_map_free_of_overlaps(rng):
    scene = place_rbcs_packed(StraightVessel(12.0, 40.0), 0.15, seed=4)
    motion = RBCMotion(scene, step=0.3, tilt=0.05, moves_per_step=40)
    accepted = sum(motion.sweep(rng, np.array([[0.0, 0.0, -50.0]])) for _ in range(5))
    assert accepted > 0
    assert_no_overlap(scene.vessel, scene.centres, scene.axes, scene.scales, rng, per_rbc=30)


#: Seeds of the R12 test in the default suite; the other seeds of 0-11 and the figure seeds
#: 3000-3005 are slow tests.
FAST_R12_SEEDS = (0, 1, 2)


@pytest.mark.parametrize(
    "seed", [pytest.param(s, marks=() if s in FAST_R12_SEEDS else pytest.mark.slow) for s in [*range(12), *range(3000, 3006)]]
)
def test_r12_reaches_ten_percent_on_every_seed(seed, rng):
    """Random sequential addition jams at 9.4-9.8 % on half of seeds 0-11; the figure maps use
    H = 500 and seeds 3000-3005."""
    vessel = StraightVessel(12.0, 500.0)
    packed = pack_rbc_arrays(vessel, 0.10, seed)
    assert_fraction_met(vessel, packed.scales, 0.10)
    assert_no_overlap(vessel, packed.centres, packed.axes, packed.scales, rng, per_rbc=30)


@pytest.mark.slow
@pytest.mark.parametrize(
    "vessel, fraction",
    [
        (StraightVessel(25.0, 200.0), 0.25),
        (StraightVessel(50.0, 100.0), 0.25),
        (CurvedVessel(amplitude=15.0), 0.20),
        (YVessel(r0=25.0, h=100.0), 0.20),
    ],
    ids=["R25_f25", "R50_f25", "curved_f20", "Y_f20"],
)
def test_packed_reaches_physiological_hematocrit(vessel, fraction, rng):
    packed = pack_rbc_arrays(vessel, fraction, seed=0)
    assert_fraction_met(vessel, packed.scales, fraction)
    assert_no_overlap(vessel, packed.centres, packed.axes, packed.scales, rng, per_rbc=20, grid_replay=vessel.kind >= 0)


def voxel_centres(grid: OccupancyGrid) -> np.ndarray:
    """``(*grid.occ.shape, 3)`` centres of every voxel of ``grid``."""
    axes = [grid.origin[d] + (np.arange(n) + 0.5) * grid.voxel for d, n in enumerate(grid.occ.shape)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)


SMALL_TREE = {"generations": 2, "root_radius": 12.0, "min_radius": 8.0, "root_length": 20.0, "bend": 0.15, "bend_points": 3}


@pytest.mark.parametrize(
    "make",
    [
        lambda: StraightVessel(12.0, 20.0),
        lambda: CurvedVessel(amplitude=15.0, mean_radius=12.0, radius_amplitude=4.0, length=30.0),
        lambda: YVessel(r0=10.0, h=16.0),
        lambda: bifurcating_tree(seed=3, **SMALL_TREE),
    ],
    ids=["straight", "curved", "generic", "network"],
)
def test_wall_labels_are_the_voxel_by_voxel_wall_test(make):
    """Blocks settled by their centre (the slope bound) give exactly the labels of testing every
    voxel centre against the padded lumen, in both layouts."""
    vessel = make()
    grid = OccupancyGrid(vessel, 0.4)
    labels = wall_labels(vessel, grid)
    outside = vessel.outside(voxel_centres(grid), grid.wall_pad, grid.wall_pad)
    np.testing.assert_array_equal(labels, np.where(outside, WALL, 0).astype(np.uint16))
    assert 0.05 < outside.mean() < 0.95
    # the packing's grid, written straight into the blocked layout, holds the same labels
    np.testing.assert_array_equal(blocked_wall_labels(vessel, grid), blocked_labels(labels))


def test_the_packing_raster_is_the_occupancy_grids(rng):
    """The label grid's sqrt-free shape test marks the voxels OccupancyGrid marks, RBC by RBC:
    its rasters never miss one (disjoint labels mean disjoint occupancy rasters)."""
    vessel = StraightVessel(25.0, 40.0)
    grid = OccupancyGrid(vessel, 0.4)
    shape = np.array(grid.occ.shape)
    assert shape[2] % Z_RUN and shape[2] > Z_RUN  # the rasters cross runs and reach the padded last one
    empty = blocked_labels(wall_labels(vessel, grid))
    np.testing.assert_array_equal(unblocked_labels(empty, shape[2]), wall_labels(vessel, grid))
    for k in range(40):
        row = np.empty((1, 7))
        row[0, :3] = rng.uniform([-12, -12, 12], [12, 12, 28])
        row[0, 3:6] = random_axes(rng, 1)[0] if k else (0.0, 0.0, 1.0)
        row[0, 6] = rng.uniform(0.6, 2.0)
        labels = empty.copy()
        _visit(labels, shape, grid.origin, grid.voxel, grid.delta, row, 7, 1)
        fresh = OccupancyGrid(vessel, 0.4)
        fresh.mark(row[0, :3], row[0, 3:6], row[0, 6])
        np.testing.assert_array_equal(unblocked_labels(labels, shape[2]) == 7, fresh.occ.astype(bool))
        assert _visit(labels, shape, grid.origin, grid.voxel, grid.delta, row, 7, 0)  # its own raster is free for it
        assert not _visit(labels, shape, grid.origin, grid.voxel, grid.delta, row, 8, 0)  # and taken for another
        _visit(labels, shape, grid.origin, grid.voxel, grid.delta, row, 7, 2)
        np.testing.assert_array_equal(labels, empty)  # clearing it leaves the empty grid


def test_the_fused_passes_leave_what_the_separate_ones_leave(rng):
    """On a crowded tube, where many trials fail: one pass testing a move and its growth
    answers what two tests answer, a retrace leaves the labels that clearing then writing
    leaves, and a growth in place those of a test then a write (or none changed), voxel for
    voxel, whatever the order the columns are visited in."""
    vessel = StraightVessel(12.0, 30.0)
    packed = pack_rbc_arrays(vessel, 0.15, seed=1)
    grid = OccupancyGrid(vessel, 0.4)
    labels = blocked_wall_labels(vessel, grid)
    args = (labels, np.array(grid.occ.shape), grid.origin, grid.voxel, grid.delta)
    rows = np.column_stack([packed.centres, packed.axes, packed.scales])
    for j in range(len(rows)):
        _visit(*args, rows[j : j + 1], j + 1, 1)
    fits, grew = [], []
    for _ in range(150):
        j = int(rng.integers(len(rows)))
        me, old = j + 1, rows[j : j + 1].copy()
        trial = old.copy()
        trial[0, :3] += rng.normal(0.0, 0.5, 3)
        trial[0, 3:6] = random_axes(rng, 1)[0] if rng.random() < 0.1 else old[0, 3:6] + rng.normal(0.0, 0.05, 3)
        trial[0, 3:6] /= np.linalg.norm(trial[0, 3:6])
        grown = trial.copy()
        grown[0, 6] *= 1.0 + rng.uniform(0.0, 0.1)
        fit = _fits_grown(*args, trial, grown, me, bool(rng.integers(2)), bool(rng.integers(2)))
        assert fit == (0 if not _visit(*args, trial, me, 0) else 2 if _visit(*args, grown, me, 0) else 1)
        fits.append(fit)
        if fit:
            target = grown if fit == 2 else trial
            expected = labels.copy()
            _visit(expected, *args[1:], old, me, 2)
            _visit(expected, *args[1:], target, me, 1)
            _retrace(*args, old, target, me, ALL_COLUMNS)
            np.testing.assert_array_equal(labels, expected)
            rows[j] = target[0]
        now = rows[j : j + 1].copy()
        bigger = now.copy()
        bigger[0, 6] *= 1.0 + rng.uniform(0.0, 0.1)
        expected = labels.copy()
        if _visit(expected, *args[1:], bigger, me, 0):
            _visit(expected, *args[1:], bigger, me, 1)
            rows[j] = bigger[0]
        grew.append(_grow(*args, now, bigger, me))
        np.testing.assert_array_equal(labels, expected)
        assert grew[-1] == (rows[j, 6] == bigger[0, 6])
    assert set(fits) == {0, 1, 2} and set(grew) == {False, True}


def built_world(tmp_path, overrides: list[str]) -> WorldSpec:
    """``cfg.world`` of the make_scene config with ``overrides``, instantiated; a ConfigError
    raised inside Hydra's instantiate comes out as itself."""
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    try:
        return instantiate(compose_cfg("make_scene", tmp_path, overrides).world)
    except InstantiationException as e:
        if isinstance(e.__cause__, ConfigError):
            raise e.__cause__ from None
        raise


TINY_NETWORK = [
    f"world.network.{k}={v}"
    for k, v in {"generations": 1, "root_radius": 12.0, "min_radius": 8.0, "root_length": 20.0}.items()
]


@pytest.mark.parametrize("world", ["straight", "curved", "network", "free"])
def test_every_world_config_takes_world_placement(world, tmp_path):
    extra = TINY_NETWORK if world == "network" else []
    assert built_world(tmp_path, [f"world={world}", *extra]).placement == "sequential"
    assert built_world(tmp_path, [f"world={world}", "world.placement=packed", *extra]).placement == "packed"


@pytest.mark.parametrize("world", ["straight", "curved", "network"])
def test_a_bad_world_placement_is_a_config_error_before_any_work(world, tmp_path):
    # a network file that does not exist: the error names world.placement, so nothing was read
    extra = ["world.network.file=no/such/network.json"] if world == "network" else []
    with pytest.raises(ConfigError) as e:
        built_world(tmp_path, [f"world={world}", "world.placement=lattice", *extra])
    assert e.value.field == "world.placement" and "sequential or packed" in str(e.value)
    with pytest.raises(ConfigError) as e:
        network_world({"file": "no/such/network.json"}, rbc_fraction=0.4, placement="packed")
    assert e.value.field == "world.rbc_fraction"


def assert_inside_the_lumen(vessel: Vessel, centres, axes, scales) -> None:
    """Every RBC fully inside the lumen: the corners of the box about each padded RBC that lie
    in it, and points on its rim and faces, are all inside (a check independent of the grids)."""
    angles = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    for c, n, s in zip(centres, axes, scales, strict=True):
        u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        ring = np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v
        rim = [c + 0.999 * 4 * s * ring + h * n for h in (-0.999 * 1.3 * s, 0.0, 0.999 * 1.3 * s)]
        assert not vessel.outside(np.concatenate(rim), wall_pad=0.0, end_pad=0.0).any()


@pytest.mark.parametrize(
    "tree, fraction",
    [
        pytest.param({"generations": 3, "root_radius": 25.0, "root_length": 30.0, "seed": 1}, 0.20, id="small_tree3_f20"),
        pytest.param({"generations": 3}, 0.20, marks=pytest.mark.slow, id="network_yaml_tree3_f20"),
    ],
)
def test_packed_fills_a_three_generation_network(tree, fraction, rng):
    """>= 20 % in a 3-generation tree (conf/world/network.yaml's in the slow case), no overlap,
    every RBC inside the lumen, RBCs in the last generation's branches too."""
    vessel = bifurcating_tree(**tree)
    packed = pack_rbc_arrays(vessel, fraction, seed=2)
    assert_fraction_met(vessel, packed.scales, fraction)
    assert_no_overlap(vessel, packed.centres, packed.axes, packed.scales, rng, per_rbc=20)
    assert_inside_the_lumen(vessel, packed.centres, packed.axes, packed.scales)
    piece, *_ = vessel.locate(packed.centres)
    leaves = np.flatnonzero(np.isin(vessel.edges[:, 1], vessel.outlets))
    assert np.isin(vessel.piece_edge[piece], leaves).sum() > 0.05 * len(packed.scales)  # the narrowest, R12.5, filled too
