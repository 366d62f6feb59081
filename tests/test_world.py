"""Vessels, RBC shape, placement, scene queries and scene files."""

import math
import re
import time

import numpy as np
import pytest

from microbot_rl import (
    CheckpointError,
    ConfigError,
    CurvedVessel,
    FreeSpace,
    PlacementError,
    RBCMotion,
    Scene,
    StraightVessel,
    WorldSpec,
    make_scene,
    place_rbcs,
)
from microbot_rl.world.rbc import (
    CENTRE_HALF,
    H_PAD_FACTOR,
    RIM_RADIUS,
    RIM_SLOPE,
    SCALE_MAX,
    SCALE_MIN,
    VOLUME_COEFF,
    bounding_radius,
    padded_extent,
    random_axes,
    rbc_volume,
    rbcs_contain,
)
from microbot_rl.world.scene import ROBOT_RADIUS


def exact_blocked(scene: Scene, pts: np.ndarray) -> np.ndarray:
    """Brute-force reference: every RBC, padded by 1 a, and the padded wall."""
    return rbcs_contain(scene.centres, scene.axes, scene.scales, pts, pad=1.0) | (
        scene.vessel.outside(pts, wall_pad=1.0, end_pad=0.0)
    )


def points_in_rbcs(scene: Scene, per_rbc: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """Uniform points inside each (unpadded) RBC, with the index of their RBC."""
    pts, owner = [], []
    for j, (c, a, s) in enumerate(zip(scene.centres, scene.axes, scene.scales, strict=True)):
        cand = c + rng.uniform(-4 * s, 4 * s, size=(per_rbc * 8, 3))
        cand = cand[rbcs_contain(c, a, [s], cand, pad=0.0)][:per_rbc]
        pts.append(cand)
        owner.append(np.full(len(cand), j))
    return np.concatenate(pts), np.concatenate(owner)


def test_straight_vessel_outside_rule():
    v = StraightVessel(10.0, 50.0)
    pts = np.array([[0, 0, 25], [8.9, 0, 25], [9.1, 0, 25], [0, 0, -0.1], [0, 0, 50.1], [0, 0, 0]])
    np.testing.assert_array_equal(v.outside(pts), [False, False, True, True, True, False])
    assert v.volume() == pytest.approx(math.pi * 100 * 50)


def test_curved_vessel_follows_its_axis_and_radius():
    v = CurvedVessel(amplitude=15.0)
    z = np.linspace(0, 500, 101)
    axis = v.centreline(z)
    assert not v.outside(axis).any()
    r = v.radius_at(z)
    inner = axis + np.stack([r - 1.01, 0 * z, 0 * z], axis=1)
    outer = axis + np.stack([r - 0.99, 0 * z, 0 * z], axis=1)
    assert not v.outside(inner).any() and v.outside(outer).all()
    zz = np.linspace(0, 500, 200001)
    vol = np.sum(math.pi * v.radius_at(zz) ** 2) * (zz[1] - zz[0])
    assert v.volume() == pytest.approx(vol, rel=1e-4)


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: StraightVessel(1.0, 100.0), "world.vessel.radius"),
        (lambda: StraightVessel(-5.0, 100.0), "world.vessel.radius"),
        (lambda: StraightVessel(10.0, 0.0), "world.vessel.length"),
        (lambda: CurvedVessel(mean_radius=10.0, radius_amplitude=10.0), "world.vessel.mean_radius"),
        (lambda: FreeSpace(extent=-1.0), "world.vessel.extent"),
        (lambda: place_rbcs(StraightVessel(50, 100), 0.4, seed=0), "world.rbc_fraction"),
        (lambda: place_rbcs(StraightVessel(50, 100), -0.1, seed=0), "world.rbc_fraction"),
        (lambda: place_rbcs(StraightVessel(50, 100), 0.1, seed=-3), "world.seed"),
    ],
)
def test_bad_world_config_names_the_field(make, field):
    with pytest.raises(ConfigError) as e:
        make()
    assert e.value.field == field and "allowed" in str(e.value)


def test_rbc_volume_matches_monte_carlo(rng):
    s = 1.7
    n = 400_000
    box = np.array([4 * s, 4 * s, 1.3 * s])  # axis along z: |h| <= 1.3 s, rho <= 4 s
    pts = rng.uniform(-box, box, size=(n, 3))
    inside = rbcs_contain(np.zeros((1, 3)), [[0, 0, 1.0]], [s], pts, pad=0.0)
    frac = inside.mean()
    mc = frac * np.prod(2 * box)
    err = math.sqrt(frac * (1 - frac) / n) * np.prod(2 * box)
    assert abs(mc - rbc_volume(s)) < 4 * err
    # The SPEC's rounded formula (4/3) pi (1.5 s)(4 s)^2 1.03 agrees to 0.4 %.
    assert VOLUME_COEFF == pytest.approx(4 / 3 * math.pi * 1.5 * 16 * 1.03, rel=4e-3)


def test_rbc_is_biconcave_thin_centre_thick_rim():
    c, a = np.zeros((1, 3)), [[0, 0, 1.0]]
    s = 2.0
    assert rbcs_contain(c, a, [s], [[0, 0, 0.99 * 0.5 * s]], pad=0)[0]
    assert not rbcs_contain(c, a, [s], [[0, 0, 1.01 * 0.5 * s]], pad=0)[0]
    assert rbcs_contain(c, a, [s], [[3.9 * s, 0, 1.2 * s]], pad=0)[0]  # rim: 0.5 s + 0.78 s
    assert not rbcs_contain(c, a, [s], [[4.01 * s, 0, 0]], pad=0)[0]


def _near_and_rim_points(rng, c, a, s: float, pad: float, pad_h: float) -> np.ndarray:
    """Points about one padded RBC: uniform in a cube around it, plus points just inside the
    corners of its padded shape (the rim circle at the top and bottom, where it reaches
    farthest), so a bound that is too tight fails."""
    half = float(bounding_radius(s, max(pad, pad_h))) + 0.5
    uniform = c + rng.uniform(-half, half, size=(20_000, 3))
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    phi = rng.uniform(0.0, 2 * np.pi, 2_000)
    rho = (RIM_RADIUS * s + pad) * (1 - 1e-9)
    h = (CENTRE_HALF * s + RIM_SLOPE * rho + pad_h) * (1 - 1e-9) * rng.choice([-1.0, 1.0], len(phi))
    rim = c + rho * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v) + h[:, None] * a
    pts = np.concatenate([uniform, rim])
    inside = pts[rbcs_contain(c, a, [s], pts, pad, pad_h)]
    assert len(inside) > len(rim)  # the rim points lie in the shape: they test the bound
    return inside


def test_every_bound_of_a_padded_rbc_holds_its_shape(rng):
    """Each place that bounds a padded RBC holds :func:`rbc_contains`'s set: the bounding sphere
    and the cylinder and box of :func:`padded_extent` (the grids' reach, the fine cells a
    moving RBC marks, the plot outlines), the coarse lists of a scene, and the voxel box of the
    placement's raster (the occupancy grid and the moving RBCs' raster mark every voxel whose
    centre lies in the raster's padded shape)."""
    n = 4
    centres = rng.uniform(-3.0, 3.0, (n, 3))
    axes = random_axes(rng, n)
    axes[0] = [0.0, 0.0, 1.0]  # along a grid axis: the box is tightest there
    scales = rng.uniform(SCALE_MIN, SCALE_MAX, n)
    for pad in (0.0, 0.35, ROBOT_RADIUS):
        for c, a, s in zip(centres, axes, scales, strict=True):
            d = _near_and_rim_points(rng, c, a, s, pad, pad) - c
            rho_max, h_max = padded_extent(s, pad)
            h = d @ a
            assert np.all(np.abs(h) < h_max)
            assert np.all(np.linalg.norm(d - h[:, None] * a, axis=1) < rho_max)
            assert np.all(np.linalg.norm(d, axis=1) < bounding_radius(s, pad))
            assert np.all(np.abs(d) < padded_extent(s, pad, a))
    # The coarse lists: a point of a padded RBC lies in a coarse cell that lists it.
    apart = np.array([[-9.0, 0, 0], [9.0, 0, 0], [0, 9.0, 0], [0, -9.0, 0]])  # each RBC in its own coarse cells
    scene = Scene(FreeSpace(20.0), centres + apart, axes, scales)
    sa = scene.arrays
    edge = scene.grid_fine * sa.ratio
    for j, (c, a, s) in enumerate(zip(scene.centres, scene.axes, scene.scales, strict=True)):
        idx = np.floor((_near_and_rim_points(rng, c, a, s, ROBOT_RADIUS, ROBOT_RADIUS) - sa.origin) / edge).astype(int)
        for cell in np.unique((idx[:, 0] * sa.dims[1] + idx[:, 1]) * sa.dims[2] + idx[:, 2]):
            assert j in sa.cell_items[sa.cell_start[cell] : sa.cell_start[cell + 1]]
    # The raster: every voxel whose centre lies in the padded shape is marked, none other.
    lone = Scene(FreeSpace(14.0))
    motion = RBCMotion(lone)
    grid = motion.grid
    voxel_centres = grid.origin + (np.indices(grid.occ.shape).reshape(3, -1).T + 0.5) * grid.voxel
    for c, a, s in zip(centres, axes, scales, strict=True):
        want = np.flatnonzero(rbcs_contain(c, a, [s], voxel_centres, grid.delta, H_PAD_FACTOR * grid.delta))
        grid.mark(c, a, s)
        assert np.array_equal(np.flatnonzero(grid.occ), want)
        grid.clear(c, a, s)
        indices, inside = motion._raster(c, a, s)
        assert inside and np.array_equal(np.sort(indices), want)


@pytest.mark.parametrize(
    "radius, length, fraction",
    [(50, 100, 0.047), (50, 100, 0.096), (25, 100, 0.116), (12, 200, 0.101)],
)
def test_placement_reaches_the_fraction_without_overlap(radius, length, fraction, rng):
    scene = place_rbcs(StraightVessel(radius, length), fraction, seed=1)
    assert abs(scene.rbc_fraction() - fraction) < 0.005
    assert np.all((scene.scales >= 1.5) & (scene.scales <= 2.0))
    pts, owner = points_in_rbcs(scene, 300, rng)
    # No point of an RBC is in another RBC ...
    for j in range(scene.n_rbc):
        others = np.delete(np.arange(scene.n_rbc), j)
        mine = pts[owner == j]
        assert not rbcs_contain(scene.centres[others], scene.axes[others], scene.scales[others], mine, pad=0.0).any()
    # ... nor outside the lumen.
    assert not scene.vessel.outside(pts, wall_pad=0.0, end_pad=0.0).any()


def test_large_test_map_places_in_seconds():
    scene = place_rbcs(StraightVessel(50, 500), 0.104, seed=2)
    assert 680 <= scene.n_rbc <= 760  # SPEC: 724 RBCs
    assert abs(scene.rbc_fraction() - 0.104) < 0.005


def test_curved_vessel_placement_stays_inside(rng):
    scene = place_rbcs(CurvedVessel(amplitude=15.0, length=150.0), 0.1, seed=4)
    pts, _ = points_in_rbcs(scene, 200, rng)
    assert not scene.vessel.outside(pts, wall_pad=0.0, end_pad=0.0).any()


def test_unreachable_fraction_raises_a_clear_error():
    with pytest.raises(PlacementError, match=r"world\.rbc_fraction = 0\.24.*cannot be reached"):
        place_rbcs(StraightVessel(12.0, 60.0), 0.24, seed=0, max_attempts_per_rbc=500)


@pytest.mark.parametrize("length", [100.0, 500.0])
def test_an_unreachable_fraction_fails_fast_with_the_ceiling_and_the_fix(length):
    t0 = time.perf_counter()
    with pytest.raises(PlacementError) as e:
        place_rbcs(StraightVessel(50.0, length), 0.25, seed=0)
    elapsed = time.perf_counter() - t0
    msg = str(e.value)
    reached = float(re.search(r"jammed at fraction (0\.\d+)", msg).group(1))
    assert 0.10 < reached < 0.25
    assert f"world.rbc_fraction <= {reached:.3f}" in msg
    # Generous bound (a loaded CI core): before the fix this ran 80 s (H100) and > 5 min (H500).
    assert elapsed < 40.0, elapsed


def test_same_seed_same_map_and_name():
    a = place_rbcs(StraightVessel(25, 100), 0.05, seed=7)
    b = place_rbcs(StraightVessel(25, 100), 0.05, seed=7)
    c = place_rbcs(StraightVessel(25, 100), 0.05, seed=8)
    assert np.array_equal(a.centres, b.centres) and a.name() == b.name()
    assert not np.array_equal(a.centres[: len(c.centres)], c.centres[: len(a.centres)])
    assert "seed7" in a.name() and "R25" in a.name()
    assert a.spec == WorldSpec(StraightVessel(25, 100), 0.05, 7)


@pytest.mark.parametrize(
    "vessel",
    [FreeSpace(extent=40.0), StraightVessel(25, 100), CurvedVessel(amplitude=15.0, length=250)],
    ids=["free", "straight", "curved"],
)
def test_scene_query_equals_brute_force(vessel, rng):
    if vessel.name == "free":
        centres = rng.uniform(-30, 30, (40, 3))
        axes = rng.normal(size=(40, 3))
        scene = Scene(vessel, centres, axes, rng.uniform(1.5, 2, 40))  # overlaps allowed here
    else:
        scene = place_rbcs(vessel, 0.08, seed=3)
    low, high = vessel.bounds()
    pts = rng.uniform(low - 3, high + 3, size=(300_000, 3))
    np.testing.assert_array_equal(scene.blocked(pts), exact_blocked(scene, pts))


def test_scene_file_roundtrip_and_errors(tmp_path, r25_scene, rng):
    path = r25_scene.save(tmp_path)
    assert path == tmp_path / f"{r25_scene.spec.name}.npz"
    back = Scene.load(path)
    assert back.vessel == r25_scene.vessel and back.seed == r25_scene.seed
    assert back.spec == r25_scene.spec
    pts = r25_scene.vessel.sample_inside(rng, 20000, 0.0)
    np.testing.assert_array_equal(back.blocked(pts), r25_scene.blocked(pts))
    with pytest.raises(CheckpointError, match="does not exist"):
        Scene.load(tmp_path / "missing.npz")
    bad = tmp_path / "corrupt.npz"
    bad.write_bytes(b"not a zip file")
    with pytest.raises(CheckpointError, match="corrupt"):
        Scene.load(bad)


def test_make_scene_caches_maps_by_spec(tmp_path):
    spec = WorldSpec(StraightVessel(25, 100), 0.05, seed=3)
    a = make_scene(spec, tmp_path)
    files = list(tmp_path.glob("*.npz"))
    assert [f.name for f in files] == [f"{spec.name}.npz"]
    assert spec.name.startswith("R25_H100_f0.05_seed3_")
    b = make_scene(spec, tmp_path)
    assert np.array_equal(a.centres, b.centres) and b.spec == spec


@pytest.mark.parametrize(
    "other",
    [
        WorldSpec(StraightVessel(25, 100), 0.0504, 3),  # a nearby fraction is another map
        WorldSpec(StraightVessel(25, 100), 0.05, 4),
        WorldSpec(StraightVessel(25, 101), 0.05, 3),
        WorldSpec(StraightVessel(25, 100), 0.05, 3, grid_fine=0.25),
        WorldSpec(StraightVessel(25, 100), 0.05, 3, placement_voxel=0.3),
    ],
    ids=["fraction", "seed", "length", "grid_fine", "placement_voxel"],
)
def test_the_cache_returns_exactly_the_scene_asked_for(tmp_path, other):
    base = WorldSpec(StraightVessel(25, 100), 0.05, 3)
    make_scene(base, tmp_path)
    assert other.name != base.name
    got = make_scene(other, tmp_path)
    assert got.spec == other
    assert abs(got.rbc_fraction() - other.rbc_fraction) < 0.002


def test_curved_vessels_of_another_mean_radius_are_other_maps(tmp_path):
    a = WorldSpec(CurvedVessel(amplitude=5.0, length=120.0), 0.05, 3)
    b = WorldSpec(CurvedVessel(amplitude=5.0, length=120.0, mean_radius=20.0), 0.05, 3)
    assert a.name != b.name
    make_scene(a, tmp_path)
    got = make_scene(b, tmp_path)
    assert got.vessel.mean_radius == 20.0 and got.spec == b


def test_a_cached_file_holding_another_spec_is_rebuilt(tmp_path):
    spec = WorldSpec(StraightVessel(25, 100), 0.05, 3)
    impostor = place_rbcs(StraightVessel(25, 100), 0.02, seed=9)
    impostor.save(tmp_path)
    (tmp_path / f"{impostor.name()}.npz").rename(tmp_path / f"{spec.name}.npz")
    got = make_scene(spec, tmp_path)
    assert got.spec == spec and abs(got.rbc_fraction() - 0.05) < 0.002
    assert Scene.load(tmp_path / f"{spec.name}.npz").spec == spec


def test_a_cached_map_placed_by_other_placement_code_is_placed_again(tmp_path, monkeypatch):
    """A placement change that moves any seed's RBCs bumps its version, and maps cached by the
    old code are then placed again: the cache never keeps what a fresh machine would not build."""
    from microbot_rl.world import maps

    spec = WorldSpec(StraightVessel(25, 100), 0.05, 3)
    fresh = make_scene(spec, tmp_path)
    assert Scene.load(tmp_path / f"{spec.name}.npz").placed_by == maps.placement_tag(spec) == "sequential-v1"
    shifted = fresh.centres + np.array([0.0, 0.0, 0.01])  # what older code placed
    old = Scene(spec.vessel, shifted, fresh.axes, fresh.scales, fresh.seed, spec.grid_fine, spec=spec)
    old.placed_by = maps.placement_tag(spec)
    old.save(tmp_path)
    assert not np.array_equal(make_scene(spec, tmp_path).centres, fresh.centres)  # same code: kept
    monkeypatch.setitem(maps.PLACEMENT_VERSIONS, "sequential", 2)
    again = make_scene(spec, tmp_path)
    np.testing.assert_array_equal(again.centres, fresh.centres)
    assert Scene.load(tmp_path / f"{spec.name}.npz").placed_by == "sequential-v2"


def test_world_spec_is_immutable_and_validated():
    spec = WorldSpec(StraightVessel(25, 100), 0.05, 3)
    with pytest.raises(AttributeError):
        spec.seed = 4
    assert spec.replace(seed=4).seed == 4 and spec.seed == 3
    with pytest.raises(ConfigError, match=r"world\.rbc_fraction"):
        spec.replace(rbc_fraction=0.3)
    assert WorldSpec.from_dict(spec.to_dict()) == spec


def test_moving_rbcs_never_overlap_each_other_or_the_robots(rng):
    scene = place_rbcs(StraightVessel(25, 60), 0.12, seed=5)
    robots = scene.vessel.sample_inside(rng, 200, 2.0)
    robots = robots[~scene.blocked(robots)][:20]
    motion = RBCMotion(scene, step=0.6, tilt=0.1, moves_per_step=40)
    start = scene.centres.copy()
    accepted = sum(motion.sweep(rng, robots) for _ in range(15))
    assert accepted > 50 and not np.allclose(start, scene.centres)
    assert not scene.blocked(robots).any()
    pts, owner = points_in_rbcs(scene, 200, rng)
    for j in range(scene.n_rbc):
        others = np.delete(np.arange(scene.n_rbc), j)
        assert not rbcs_contain(scene.centres[others], scene.axes[others], scene.scales[others], pts[owner == j], 0.0).any()
    # The incrementally updated grids answer like freshly built ones.
    probe = scene.vessel.sample_inside(rng, 100_000, -2.0)
    np.testing.assert_array_equal(scene.blocked(probe), exact_blocked(scene, probe))
