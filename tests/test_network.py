"""Vessel networks: the generator's Murray law, the lumen against a brute-force sphere sweep,
the junction rule, the sensor, the simulator and placement on a network, and the file formats."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from microbot_rl import ConfigError, RobotParams, Scene, Simulator, VoxelSensor, WorldSpec, make_scene, place_rbcs
from microbot_rl.errors import NetworkError
from microbot_rl.world.network import (
    EXAMPLE_NETWORK,
    EXAMPLE_TREE,
    JSON_SCHEMA,
    TreeParams,
    VesselNetwork,
    bifurcating_tree,
    load_network,
    locate_one,
    network_to_json,
    network_world,
    save_json,
    save_vtk,
)
from microbot_rl.world.rbc import cells_contain
from microbot_rl.world.vessel import Vessel
from tests.helpers import ROOT, compose_cfg

#: A small 3-generation tree (radii 20 -> 10 a) with curved children: fast grids, every feature.
SMALL = {"generations": 3, "root_radius": 20.0, "min_radius": 8.0, "root_length": 50.0, "bend": 0.15, "bend_points": 3}


@pytest.fixture(scope="module")
def tree() -> VesselNetwork:
    return bifurcating_tree(seed=1, **SMALL)


# --- a brute-force reference: the lumen as the sweep of balls along each piece -------------------


def sweep_distance(net: VesselNetwork, pts: np.ndarray) -> np.ndarray:
    """``(n, S)``: min over t of ``|x - c(t)| - r(t)`` per piece, by ternary search (the function
    is convex in t), i.e. the signed distance to each round cone, from its definition."""
    a, b = net.pieces[None, :, 0], net.pieces[None, :, 1]
    ra, rb = net.piece_radius[None, :, 0], net.piece_radius[None, :, 1]
    x = pts[:, None, :]

    def f(t):
        return np.linalg.norm(x - (a + t[..., None] * (b - a)), axis=-1) - (ra + t * (rb - ra))

    lo, hi = np.zeros((len(pts), len(net.pieces))), np.ones((len(pts), len(net.pieces)))
    for _ in range(60):
        m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        left = f(m1) < f(m2)
        hi, lo = np.where(left, m2, hi), np.where(left, lo, m1)
    return np.minimum(f(0.5 * (lo + hi)), np.minimum(f(np.zeros_like(lo)), f(np.ones_like(lo))))


def plane_margin(net: VesselNetwork, pts: np.ndarray) -> np.ndarray:
    """``(n, S)``: the smallest distance past the end planes of each piece's edge (inf if none),
    the planes rebuilt from the graph: through each inlet and outlet, normal along its edge."""
    margin = np.full((len(pts), len(net.pieces)), np.inf)
    for node in [*net.inlets, *net.outlets]:
        (e,) = np.flatnonzero((net.edges == node).any(axis=1))
        verts = net.centreline(e)
        a, b = (verts[0], verts[1]) if net.edges[e, 0] == node else (verts[-1], verts[-2])
        n = (b - a) / np.linalg.norm(b - a)
        cols = net.piece_edge == e
        margin[:, cols] = np.minimum(margin[:, cols], ((pts - a) @ n)[:, None])
    return margin


def reference_outside(net, pts, wall_pad, end_pad):
    """Outside per the documented rule, and the distance of each point from the decision."""
    slack = np.minimum(-sweep_distance(net, pts) - wall_pad, plane_margin(net, pts) - end_pad).max(axis=1)
    return slack < 0, np.abs(slack)


def probe_points(net: VesselNetwork, rng: np.random.Generator, n: int) -> np.ndarray:
    """Points spread over the box, around the nodes (junctions and ends), at the walls and at
    the end planes."""
    low, high = net.bounds()
    box = rng.uniform(low - 5, high + 5, (n, 3))
    node = net.nodes[rng.integers(len(net.nodes), size=n)] + rng.normal(0.0, 10.0, (n, 3))
    k = rng.integers(len(net.pieces), size=n)
    t = rng.uniform(-0.1, 1.1, n)
    axis = net.pieces[k, 1] - net.pieces[k, 0]
    side = np.cross(axis, rng.normal(size=(n, 3)))
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    r = net.piece_radius[k, 0] + np.clip(t, 0, 1) * (net.piece_radius[k, 1] - net.piece_radius[k, 0])
    wall = net.pieces[k, 0] + t[:, None] * axis + (r + rng.uniform(-3.0, 3.0, n))[:, None] * side
    ends = np.concatenate([net.inlets, net.outlets])
    end = net.nodes[ends[rng.integers(len(ends), size=n)]] + rng.uniform(-1.0, 1.0, (n, 3)) * [[8.0, 8.0, 8.0]]
    return np.concatenate([box, node, wall, end])


# --- the generator ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "params",
    [
        {"generations": 1},
        {"generations": 3},
        {"generations": 4, "asymmetry": 0.6},
        {"generations": 4, "asymmetry": 0.3, "seed": 5},
        {"generations": 2, "murray_exponent": 2.7, "bend": 0.2},
    ],
    ids=str,
)
def test_murray_law_holds_at_every_node(params):
    net = bifurcating_tree(**params)
    p = TreeParams(**params)
    k = p.murray_exponent
    splits = 0
    for node in range(len(net.nodes)):
        incoming = np.flatnonzero(net.edges[:, 1] == node)
        outgoing = np.flatnonzero(net.edges[:, 0] == node)
        if len(outgoing) and len(incoming):
            (parent,) = incoming
            assert len(outgoing) == 2
            np.testing.assert_allclose(net.edge_radius[parent] ** k, np.sum(net.edge_radius[outgoing] ** k), rtol=1e-12)
            splits += 1
    assert net.edge_radius[0] == p.root_radius and net.edge_radius.min() >= p.min_radius
    assert len(net.edges) == 2 * splits + 1 and splits <= 2**p.generations - 1
    # the root is the inlet, the leaves the outlets
    assert net.inlets.tolist() == [0] and sorted(net.outlets) == sorted(np.flatnonzero(net.degree == 1)[1:])


def test_asymmetric_trees_reach_the_minimum_radius_and_stop_there():
    net = bifurcating_tree(generations=4, asymmetry=0.5, seed=2)
    assert net.edge_radius.max() == 50.0 and net.edge_radius.min() == 12.0
    # an edge too thin for two children of 12 a has none (a leaf before the last generation)
    thin = np.flatnonzero(net.edge_radius**3 < 2 * 12.0**3)
    assert len(thin) and all(net.degree[net.edges[e, 1]] == 1 for e in thin)


def test_trees_are_seeded_3d_and_their_parameters_are_checked():
    a, b = bifurcating_tree(seed=3), bifurcating_tree(seed=3)
    assert a == b and a.to_dict() == b.to_dict() and a != bifurcating_tree(seed=4)
    assert np.ptp(a.nodes, axis=0).min() > 50  # rotated bifurcation planes: spread in x, y and z
    with pytest.raises(ConfigError, match=r"world\.network\.generations"):
        bifurcating_tree(generations=0)
    with pytest.raises(ConfigError, match=r"world\.network\.min_radius"):
        bifurcating_tree(min_radius=0.5)
    with pytest.raises(ConfigError, match=r"world\.network\.lengths"):
        bifurcating_tree(generations=2, lengths=(100.0, 80.0))
    lengths = bifurcating_tree(generations=2, lengths=(100.0, 60.0, 30.0), length_jitter=0.0, bend=0.0).edge_length
    np.testing.assert_allclose(lengths, [100, 60, 60, 30, 30, 30, 30])


# --- the lumen ---------------------------------------------------------------------------------


@pytest.mark.parametrize("wall_pad, end_pad", [(1.0, 0.0), (0.0, 0.0), (2.5, 1.5), (-6.0, -1.0)])
def test_inside_test_equals_the_brute_force_sweep(tree, wall_pad, end_pad, rng):
    pts = probe_points(tree, rng, 400)
    want, slack = reference_outside(tree, pts, wall_pad, end_pad)
    clear = slack > 1e-6
    got = tree.outside(pts, wall_pad, end_pad)
    np.testing.assert_array_equal(got[clear], want[clear])
    assert 0.2 < want.mean() < 0.9 and clear.mean() > 0.99


def test_ends_are_closed_like_the_straight_vessel():
    # one edge from (0,0,0) to (0,0,H): the straight vessel R, H exactly
    from microbot_rl import StraightVessel

    net = VesselNetwork([[0, 0, 0], [0, 0, 100]], [[0, 1]], [10.0])
    straight = StraightVessel(10.0, 100.0)
    grid = np.stack(np.meshgrid(*[np.linspace(-13, 13, 27)] * 2, np.linspace(-4, 104, 109), indexing="ij"), -1).reshape(-1, 3)
    for pads in [(1.0, 0.0), (1.0, 2.0), (0.0, 0.0)]:
        np.testing.assert_array_equal(net.outside(grid, *pads), straight.outside(grid, *pads))
    assert net.slope() == 0.0 and net.inlets.tolist() == [0] and net.outlets.tolist() == [1]


def test_volume_is_exact_for_cylinders_and_cones_and_bounds_hold_the_lumen(tree, rng):
    u = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])
    start = np.array([1.3, 2.1, 0.7])
    # a tilted cylinder, as one edge and as two collinear edges (the joint ball adds nothing)
    for net in (
        VesselNetwork([start, start + 150 * u], [[0, 1]], [25.0]),
        VesselNetwork([start, start + 60 * u, start + 150 * u], [[0, 1], [1, 2]], [25.0, 25.0]),
    ):
        assert abs(net.volume() / (math.pi * 25.0**2 * 150) - 1) < 5e-4
    # a cut round cone: its cross-section radius integrated along the axis
    cone = VesselNetwork([start, start + 150 * u], [[0, 1]], [[25.0, 15.0]])
    h = np.linspace(0, 150, 200_001)
    sa = 10.0 / 150
    q = np.where(h < 25 * sa, np.sqrt(np.maximum(25**2 - h**2, 0)), (25 - h * sa) / math.sqrt(1 - sa**2))
    q = np.where(h > 150 + 15 * sa, np.sqrt(np.maximum(15**2 - (h - 150) ** 2, 0)), q)
    assert abs(cone.volume() / np.trapezoid(math.pi * q**2, h) - 1) < 5e-4
    # a tree: the quadrature agrees with a Monte Carlo count of the inside test
    low, high = tree.bounds()
    pts = rng.uniform(low, high, (400_000, 3))
    inside = ~tree.outside(pts, 0.0, 0.0)
    mc, err = inside.mean() * np.prod(high - low), inside.std() / math.sqrt(len(pts)) * np.prod(high - low)
    assert abs(tree.volume() - mc) < 4 * err + 0.005 * mc
    # nothing inside lies beyond the box
    wide = rng.uniform(low - 30, high + 30, (200_000, 3))
    out_of_box = ((wide < low) | (wide > high)).any(axis=1)
    assert tree.outside(wide[out_of_box], 0.0, 0.0).all()
    assert tree.sample_inside(rng, 500, 1.0).shape == (500, 3)
    assert not tree.outside(tree.sample_inside(rng, 500, 1.0), 1.0, 1.0).any()


def test_locate_follows_the_junction_rule_and_agrees_with_outside(tree, rng):
    pts = probe_points(tree, rng, 300)
    piece, t, radial, radius = tree.locate(pts)
    np.testing.assert_array_equal(piece == -1, tree.outside(pts, 0.0, 0.0))
    hit = piece >= 0
    k = piece[hit]
    a, b = tree.pieces[k, 0], tree.pieces[k, 1]
    u = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
    h = np.einsum("ij,ij->i", pts[hit] - a, u)
    np.testing.assert_allclose(t[hit], np.clip(h / np.linalg.norm(b - a, axis=1), 0, 1))
    np.testing.assert_allclose(radial[hit], pts[hit] - a - h[:, None] * u, atol=1e-9)
    assert (np.linalg.norm(radial[hit], axis=1) <= radius[hit] * (1 + 1e-9)).all()
    # the chosen piece holds the point and has the smallest normalised radial distance of those that do
    holds = (sweep_distance(tree, pts[hit]) <= 1e-6) & (plane_margin(tree, pts[hit]) >= -1e-6)
    assert holds[np.arange(hit.sum()), k].all()
    shared = np.flatnonzero(holds.sum(axis=1) > 1)
    assert len(shared) > 20  # points at junctions and joints
    for i in shared[:300]:
        x = pts[hit][i]
        norms = {}
        for j in np.flatnonzero(holds[i]):
            aj, bj = tree.pieces[j]
            uj = (bj - aj) / np.linalg.norm(bj - aj)
            hj = (x - aj) @ uj
            norms[j] = np.linalg.norm(x - aj - hj * uj) / cross_section(tree, j, hj)
        assert norms[k[i]] <= min(norms.values()) + 1e-12
        assert math.isclose(norms[k[i]], np.linalg.norm(radial[hit][i]) / radius[hit][i], rel_tol=1e-9, abs_tol=1e-12)
    # the compiled one-point version is the same function
    x = pts[np.flatnonzero(hit)[0]]
    assert locate_one(tree.params, *x)[0] == piece[np.flatnonzero(hit)[0]]
    assert locate_one(tree.params, 1e6, 0.0, 0.0)[0] == -1


def cross_section(net: VesselNetwork, j: int, h: float) -> float:
    """The round cone's cross-section radius at axial ``h``, from the hull of its end balls."""
    (a, b), (ra, rb) = net.pieces[j], net.piece_radius[j]
    length = np.linalg.norm(b - a)
    sa = (ra - rb) / length
    ca = math.sqrt(1 - sa * sa)
    if h < ra * sa:
        return math.sqrt(max(ra * ra - h * h, 0))
    if h > length + rb * sa:
        return math.sqrt(max(rb * rb - (h - length) ** 2, 0))
    return (ra - h * sa) / ca


def test_locate_in_a_straight_tube_gives_its_cylindrical_coordinates():
    net = VesselNetwork([[0, 0, 0], [0, 0, 100]], [[0, 1]], [10.0])
    piece, t, radial, radius = net.locate(np.array([[3.0, -4.0, 25.0], [0.0, 0.0, 100.5], [10.5, 0, 50]]))
    assert piece.tolist() == [0, -1, -1]
    np.testing.assert_allclose([t[0], radius[0]], [0.25, 10.0])
    np.testing.assert_allclose(radial[0], [3.0, -4.0, 0.0])


# --- scenes, sensing, placement, simulation ---------------------------------------------------


@pytest.fixture(scope="module")
def tree_scene(tree) -> Scene:
    return place_rbcs(tree, 0.03, seed=3000, grid_fine=1.0)


def test_placement_fills_a_network_without_overlap(tree_scene, tree, rng):
    assert abs(tree_scene.rbc_fraction() - 0.03) < 0.003 and tree_scene.n_rbc >= 8
    # every RBC lies in the lumen: sampled points of each padded-by-0 cell are inside
    assert not tree.outside(tree_scene.centres, 0.0, 0.0).any()
    probes = tree_scene.centres[:, None, :] + rng.normal(0.0, 3.0, (tree_scene.n_rbc, 200, 3))
    in_cell = np.stack(
        [
            cells_contain(
                tree_scene.centres[i : i + 1], tree_scene.axes[i : i + 1], tree_scene.scales[i : i + 1], probes[i], pad=0.0
            )
            for i in range(tree_scene.n_rbc)
        ]
    )
    assert not tree.outside(probes[in_cell], 0.0, 0.0).any()


def test_scene_queries_and_the_sensor_equal_brute_force_on_a_network(tree_scene, tree, rng):
    pts = probe_points(tree, rng, 1000)
    want = cells_contain(tree_scene.centres, tree_scene.axes, tree_scene.scales, pts, pad=1.0) | tree.outside(pts, 1.0, 0.0)
    np.testing.assert_array_equal(tree_scene.blocked(pts), want)
    sensor = VoxelSensor(11, 2.5)
    pos = tree.sample_inside(rng, 256, 0.0)
    pos = np.concatenate([pos[~tree_scene.blocked(pos)][:12], tree.nodes[tree.degree == 3][:4]])
    ori = rng.normal(size=(len(pos), 3))
    got = sensor.sense(tree_scene.arrays, pos, ori)
    centres = sensor.voxel_centres(pos, ori)
    blocked = cells_contain(tree_scene.centres, tree_scene.axes, tree_scene.scales, centres, pad=1.0)
    np.testing.assert_array_equal(got, (blocked | tree.outside(centres, 1.0, 0.0)).astype(np.uint8))
    assert 0.05 < got.mean() < 0.95


@pytest.mark.parametrize("flow", [(0.0, 0.0, 0.0), (60.0, -40.0, 80.0)])
def test_no_robot_ever_leaves_the_lumen_or_enters_a_cell(tree_scene, tree, flow, rng):
    starts = np.concatenate([tree.sample_inside(rng, 64, 1.0), tree.nodes[tree.degree == 3]])
    starts = starts[~tree_scene.blocked(starts)][:24]
    sim = Simulator(tree_scene, RobotParams(noise=True, flow=flow), n_robots=len(starts), seed=7)
    sim.reset(starts, rng.normal(size=(len(starts), 3)))
    collisions = 0
    for _ in range(60):
        collisions += sim.step(rng.uniform(-1.0, 1.0, (len(starts), 2))).sum()
        in_cell = cells_contain(tree_scene.centres, tree_scene.axes, tree_scene.scales, sim.pos, pad=1.0)
        assert not (in_cell | tree.outside(sim.pos, 1.0, 0.0)).any()
    assert collisions > 0  # robots did reach walls and cells


def test_a_network_world_config_builds_a_scene(tmp_path):
    spec = network_world({**SMALL, "seed": 2}, rbc_fraction=0.02, seed=3001, grid_fine=1.0)
    scene = make_scene(spec, tmp_path)
    assert isinstance(spec.vessel, VesselNetwork) and scene.n_rbc > 0
    again = Scene.load(tmp_path / f"{spec.name}.npz")
    assert again.vessel == spec.vessel and again.spec == spec
    assert WorldSpec.from_dict(json.loads(json.dumps(spec.to_dict()))) == spec
    cfg = compose_cfg("make_scene", tmp_path, ["world=network", f"world.network.file={EXAMPLE_NETWORK.relative_to(ROOT)}"])
    from hydra.utils import instantiate

    assert instantiate(cfg.world).vessel == load_network(EXAMPLE_NETWORK)


# --- files -------------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".json", ".vtp", ".vtk"])
def test_files_round_trip_the_generated_tree(tree, tmp_path, suffix):
    path = tmp_path / f"tree{suffix}"
    (save_json if suffix == ".json" else save_vtk)(tree, path)
    back = load_network(path)
    np.testing.assert_array_equal(back.nodes, tree.nodes)
    np.testing.assert_array_equal(back.edges, tree.edges)
    np.testing.assert_array_equal(back.params, tree.params)  # the same lumen, float for float
    assert back.inlets.tolist() == tree.inlets.tolist() and back.outlets.tolist() == tree.outlets.tolist()
    if suffix == ".json":
        assert back == tree


def test_vtk_lines_with_varying_radius_and_units(tmp_path):
    net = VesselNetwork(
        [[0, 0, 0], [0, 0, 100], [40, 0, 160], [-40, 0, 160]],
        [[0, 1], [1, 2], [1, 3]],
        [[20.0, 18.0, 16.0], 12.0, [12.0, 10.0]],
        [[[0, 0, 50]], [], []],
    )
    save_vtk(net, tmp_path / "half.vtp", radius_array="Radius")
    back = load_network(tmp_path / "half.vtp", scale=0.5, radius_array="Radius")  # 1 file unit = 0.5 a
    np.testing.assert_allclose(back.nodes, net.nodes * 0.5)
    np.testing.assert_allclose(back.piece_radius, net.piece_radius * 0.5)
    # a varying radius becomes its Poiseuille equivalent: int dl / r^4 over the edge is kept
    r0, r1, r2, half = 10.0, 9.0, 8.0, 25.0
    resistance = half * (r0**-3 - r1**-3) / (3 * (r1 - r0)) + half * (r1**-3 - r2**-3) / (3 * (r2 - r1))
    np.testing.assert_allclose(back.edge_length[0] / back.edge_radius[0] ** 4, resistance, rtol=1e-12)
    with pytest.raises(NetworkError, match=r"half\.vtp has no point array 'MaximumInscribedSphereRadius'"):
        load_network(tmp_path / "half.vtp")


def test_the_shipped_example_is_the_generator_s_and_valid(tmp_path):
    shipped = json.loads(EXAMPLE_NETWORK.read_text())
    assert shipped == network_to_json(bifurcating_tree(EXAMPLE_TREE))
    assert set(shipped) <= set(JSON_SCHEMA["properties"]) and len(shipped["edges"]) == 15
    assert any("points" in e for e in shipped["edges"])  # curved edges
    assert (ROOT / "results" / "networks" / "example.png").is_file()


def write(path: Path, doc) -> Path:
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return path


GOOD = {
    "nodes": [[0, 0, 0], [0, 0, 50], [20, 0, 80]],
    "edges": [{"nodes": [0, 1], "radius": 10}, {"nodes": [1, 2], "radius": 8}],
}


@pytest.mark.parametrize(
    "doc, message",
    [
        ('{"nodes": [[0, 0, 0]', "is not valid JSON"),
        ('{"nodes": [[0, 0, NaN], [0, 0, 50]], "edges": [{"nodes": [0, 1], "radius": 10}]}', "NaN is not a number"),
        ({**GOOD, "edges": [{"nodes": [0, 1], "radius": -2}, GOOD["edges"][1]]}, r"edges\[0\]\.radius = -2"),
        (
            {
                **GOOD,
                "nodes": [*GOOD["nodes"], [90, 0, 0], [99, 0, 0]],
                "edges": [*GOOD["edges"], {"nodes": [3, 4], "radius": 5}],
            },
            "disconnected",
        ),
        ({**GOOD, "edges": [{"nodes": [0, 7], "radius": 10}]}, r"edges\[0\] = \[0, 7\] names a node outside"),
        ({**GOOD, "edges": [{"nodes": [0, 1], "radius": [10, 9, 8]}, GOOD["edges"][1]]}, "one per centreline vertex"),
        ({**GOOD, "inlets": [1]}, "each must be a distinct node of degree 1"),
        ({**GOOD, "edge": []}, "unknown keys"),
        ({**GOOD, "edges": [{"nodes": [0, 1], "radius": 10, "points": [[0, 0, -20]]}, GOOD["edges"][1]]}, "bends back"),
    ],
    ids=range(9),
)
def test_bad_files_get_an_error_naming_the_file(tmp_path, doc, message):
    path = write(tmp_path / "bad.json", doc)
    with pytest.raises(NetworkError, match=message) as err:
        load_network(path)
    assert str(path) in str(err.value)


def test_missing_unknown_and_corrupt_files(tmp_path):
    with pytest.raises(NetworkError, match=r"network file .*nowhere\.json does not exist"):
        load_network(tmp_path / "nowhere.json")
    with pytest.raises(NetworkError, match=r"unknown format '\.stl'"):
        load_network(write(tmp_path / "tree.stl", "solid"))
    for name in ("junk.vtp", "junk.vtk"):
        with pytest.raises(NetworkError, match=rf"{name} is corrupt or holds no polydata lines"):
            load_network(write(tmp_path / name, "<VTKFile type='PolyData'> not really"))
    assert load_network(write(tmp_path / "good.json", GOOD)).outlets.tolist() == [2]


def test_a_network_is_a_vessel_like_the_others(tree):
    d = tree.to_dict()
    assert Vessel.from_dict(json.loads(json.dumps(d))) == tree and hash(Vessel.from_dict(d)) == hash(tree)
    assert tree.label().startswith("tree_g3_seed1_") and repr(tree).startswith("VesselNetwork(")
    assert tree.pieces.shape == (len(tree.piece_edge), 2, 3) and tree.piece_radius.shape == (len(tree.piece_edge), 2)
    assert len(tree.edge_radius) == len(tree.edge_length) == len(tree.edges) == 15
    # curved edges are split into pieces whose lengths add up to the centreline length
    lengths = np.bincount(tree.piece_edge, np.linalg.norm(tree.pieces[:, 1] - tree.pieces[:, 0], axis=1))
    np.testing.assert_allclose(lengths, tree.edge_length)
    assert len(tree.pieces) > len(tree.edges)
