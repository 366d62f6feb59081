"""Blood flow against theory: Hagen-Poiseuille networks (Kirchhoff at every node, series and
parallel resistances), the Poiseuille profile a passive tracer rides, its analytic vorticity,
Zöttl & Stark's swinging and tumbling orbits of a swimmer in a tube, and RBCs carried by the
flow without overlapping."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from numba import njit

from microbot_rl import ConfigError, CurvedVessel, Scene, Simulator, StraightVessel
from microbot_rl.world.flow import (
    PIECE_WIDTH,
    FlowParams,
    NetworkFlow,
    PoiseuilleTube,
    UniformFlow,
    conductance,
    locate_piece,
    locate_piece_scan,
    solve_network,
)
from microbot_rl.world.network import bifurcating_tree
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.round_cones import grid_cell, grid_pieces
from tests.helpers import compose_cfg


def murray_tree(rng: np.random.Generator, generations: int, root_radius: float = 50.0):
    """A bifurcating tree as plain arrays: a parent vessel from the inlet node 0, then
    ``generations`` levels of bifurcations with Murray radii ``r_p^3 = r_1^3 + r_2^3`` (random
    split), branches turned 25-45 degrees off their parent and 6-10 radii long. Some edges are
    stored against the flow (the solver must not care)."""
    nodes = [np.zeros(3), np.array([0.0, 0.0, 8 * root_radius])]
    edges, radius = [[0, 1]], [root_radius]
    tips = [(1, np.array([0.0, 0.0, 1.0]), root_radius)]
    for _ in range(generations):
        grown = []
        for node, heading, r in tips:
            f = rng.uniform(0.35, 0.65)
            side = np.cross(heading, rng.normal(size=3))
            side /= np.linalg.norm(side)
            for share, sign in ((f, 1.0), (1 - f, -1.0)):
                rc = r * share ** (1 / 3)
                turn = math.radians(rng.uniform(25, 45))
                d = math.cos(turn) * heading + sign * math.sin(turn) * side
                nodes.append(nodes[node] + rng.uniform(6, 10) * r * d)
                edges.append([node, len(nodes) - 1])
                radius.append(rc)
                grown.append((len(nodes) - 1, d, rc))
        tips = grown
    nodes, edges, radius = np.array(nodes), np.array(edges), np.array(radius)
    length = np.linalg.norm(nodes[edges[:, 1]] - nodes[edges[:, 0]], axis=1)
    outlets = np.array([t[0] for t in tips])
    return nodes, edges, radius, length, np.array([0]), outlets


def net_outflow(n: int, edges: np.ndarray, flow: np.ndarray) -> np.ndarray:
    """Flow out of each node minus flow into it, from the edge flows alone."""
    net = np.zeros(n)
    np.add.at(net, edges[:, 0], flow)
    np.add.at(net, edges[:, 1], -flow)
    return net


def as_network(nodes, edges, radius, length, inlets, outlets):
    """The network contract's attributes, one straight piece per edge."""
    return SimpleNamespace(
        nodes=nodes,
        edges=edges,
        edge_radius=radius,
        edge_length=length,
        inlets=inlets,
        outlets=outlets,
        pieces=nodes[edges],
        piece_edge=np.arange(len(edges)),
        piece_radius=np.repeat(radius[:, None], 2, axis=1),
    )


@pytest.mark.parametrize("generations", [1, 2, 3, 4])
@pytest.mark.parametrize("drive", ["flow", "pressure"])
def test_mass_is_conserved_at_every_node_of_random_murray_trees(generations, drive):
    for seed in range(5):
        nodes, edges, radius, length, inlets, outlets = murray_tree(np.random.default_rng(seed), generations)
        flip = np.random.default_rng(seed + 100).random(len(edges)) < 0.3
        edges = np.where(flip[:, None], edges[:, ::-1], edges)
        given = {"inlet_flow": 7.5e5} if drive == "flow" else {"inlet_pressure": 300.0}
        sol = solve_network(nodes, edges, radius, length, inlets, outlets, **given)
        net = net_outflow(len(nodes), edges, sol.flow)
        q_in = net[inlets].sum()
        interior = np.setdiff1d(np.arange(len(nodes)), np.r_[inlets, outlets])
        assert np.abs(net[interior]).max() <= 1e-9 * q_in
        assert net[outlets].sum() == pytest.approx(-q_in, rel=1e-12)
        if drive == "flow":
            assert q_in == pytest.approx(7.5e5, rel=1e-12)
        # Pressure falls along every edge in the direction the blood flows (no loops, one inlet).
        down = np.where(sol.flow > 0, 1, -1)
        assert np.all(down * (sol.pressure[edges[:, 0]] - sol.pressure[edges[:, 1]]) > 0)
        assert np.allclose(sol.mean_speed, sol.flow / (math.pi * radius**2), rtol=1e-15)
        assert np.all(sol.pressure[outlets] == 0.0)


def test_a_pressure_driven_tube_carries_the_hagen_poiseuille_flow():
    for r, length, dp in [(12.0, 100.0, 5.0), (50.0, 500.0, 0.3), (3.5, 17.0, 42.0)]:
        sol = solve_network(np.zeros((2, 3)), [[0, 1]], [r], [length], [0], [1], inlet_pressure=dp)
        assert sol.flow[0] == pytest.approx(math.pi * r**4 * dp / (8 * length), rel=1e-12)
        assert sol.mean_speed[0] == pytest.approx(r**2 * dp / (8 * length), rel=1e-12)


def test_resistances_add_in_series_and_conductances_in_parallel():
    radius, length, dp = np.array([10.0, 6.0, 14.0]), np.array([80.0, 30.0, 120.0]), 9.0
    resistance = 8 * length / (math.pi * radius**4)
    series = solve_network(np.zeros((4, 3)), [[0, 1], [1, 2], [2, 3]], radius, length, [0], [3], inlet_pressure=dp)
    q = dp / resistance.sum()
    assert np.allclose(series.flow, q, rtol=1e-12)
    # Each node's pressure is the inlet's less the drop over the resistances before it.
    assert np.allclose(series.pressure, dp - q * np.r_[0.0, np.cumsum(resistance)], rtol=1e-12, atol=1e-12)
    parallel = solve_network(np.zeros((2, 3)), [[0, 1], [0, 1], [1, 0]], radius, length, [0], [1], inlet_pressure=dp)
    assert np.allclose(parallel.flow * [1, 1, -1], dp * conductance(radius, length), rtol=1e-12)
    # A given inlet flow splits in proportion to the conductances.
    split = solve_network(np.zeros((2, 3)), [[0, 1], [0, 1], [0, 1]], radius, length, [0], [1], inlet_flow=100.0)
    g = conductance(radius, length)
    assert np.allclose(split.flow, 100.0 * g / g.sum(), rtol=1e-12)


def test_network_errors_name_their_key():
    nodes = np.zeros((3, 3))
    with pytest.raises(ConfigError, match=r"world\.vessel .*connected to an outlet"):
        solve_network(nodes, [[0, 1]], [1.0], [1.0], [0], [1], inlet_flow=1.0)
    with pytest.raises(ConfigError, match=r"world\.vessel .*positive"):
        solve_network(nodes, [[0, 1], [1, 2]], [1.0, -1.0], [1.0, 1.0], [0], [2], inlet_flow=1.0)
    with pytest.raises(ConfigError, match=r"world\.flow\.drive"):
        solve_network(nodes, [[0, 1], [1, 2]], [1.0, 1.0], [1.0, 1.0], [0], [2], inlet_flow=1.0, inlet_pressure=1.0)
    with pytest.raises(ConfigError, match=r"world\.flow\.kind"):
        FlowParams(kind="plug")
    with pytest.raises(ConfigError, match=r"world\.flow\.mean_speed"):
        FlowParams(kind="poiseuille", mean_speed=-0.5)
    with pytest.raises(ConfigError, match=r"world\.flow\.mean_speed"):
        FlowParams(kind="uniform", mean_speed=0.5)
    with pytest.raises(ConfigError, match=r"physics\.flow"):
        FlowParams(kind="poiseuille", mean_speed=0.5).field(StraightVessel(25, 100), (10.0, 0.0, 0.0), 100.0)
    with pytest.raises(ConfigError, match=r"world\.flow\.kind"):
        FlowParams(kind="poiseuille", mean_speed=0.5).field(CurvedVessel(), (0.0, 0.0, 0.0), 100.0)


def test_the_poiseuille_config_gives_the_tube_profile_in_units_of_v_sp(tmp_path):
    from hydra.utils import instantiate

    cfg = compose_cfg("train", tmp_path, ["world/flow=poiseuille", "world.flow.mean_speed=0.25"])
    field = instantiate(cfg.world.flow).field(StraightVessel(25, 100), tuple(cfg.physics.flow), cfg.physics.v_sp)
    assert isinstance(field, PoiseuilleTube)
    assert field.velocity(np.zeros(3))[2] == pytest.approx(2 * 0.25 * cfg.physics.v_sp)
    assert isinstance(instantiate(compose_cfg("train", tmp_path).world.flow).field(None, (1.0, 2.0, 3.0), 100.0), UniformFlow)


def tracers(mean: float, radius: float, n_rings: int = 12, n_angles: int = 5):
    """Passive tracers (``v_sp = 0``, no noise) on rings of equal area in a tube of Poiseuille
    flow: ``s = r^2/R^2`` at the midpoints ``(k + 1/2) / n_rings``."""
    s = (np.arange(n_rings) + 0.5) / n_rings
    phi = 2 * np.pi * (np.arange(n_angles) + 0.3) / n_angles
    r = radius * np.sqrt(s)[:, None]
    starts = np.stack([r * np.cos(phi), r * np.sin(phi), np.full((n_rings, n_angles), 5.0)], axis=-1).reshape(-1, 3)
    scene = Scene(StraightVessel(radius + 1.0, 400.0), grid_fine=1.0)
    physics = RobotParams(v_sp=0.0, noise=False)
    sim = Simulator(scene, physics, n_robots=len(starts), flow=PoiseuilleTube(mean, radius))
    sim.reset(starts, np.tile([0.0, 0.0, 1.0], (len(starts), 1)))
    return sim, starts


def test_a_passive_tracer_rides_the_profile_and_its_cross_section_mean_is_the_mean_speed():
    mean, radius, steps = 40.0, 10.0, 10
    sim, starts = tracers(mean, radius)
    for _ in range(steps):
        sim.step(np.zeros((sim.n, 2)))
    t = steps * sim.params.t_c
    speed = (sim.pos[:, 2] - starts[:, 2]) / t
    r2 = (starts[:, :2] ** 2).sum(axis=1) / radius**2
    assert np.allclose(speed, 2 * mean * (1 - r2), rtol=1e-9)
    assert np.allclose(sim.pos[:, :2], starts[:, :2], atol=1e-12)
    # Equal-area rings: the tracers' mean is the cross-section mean, exactly for this profile.
    assert speed.mean() == pytest.approx(mean, rel=1e-9)
    # Each tracer's heading turns in the plane of the axis at half the vorticity, 2 U r / R^2.
    r = np.sqrt(r2) * radius
    tilt = np.arccos(np.clip(sim.ori[:, 2], -1, 1))
    assert np.allclose(tilt, 2 * mean * r / radius**2 * t, rtol=1e-9)
    outward = (sim.ori[:, :2] * starts[:, :2]).sum(axis=1)
    assert np.all(outward > 0)  # a heading downstream turns towards the wall (upstream: to the axis)


def curl(field, pts: np.ndarray, h: float = 1e-4) -> np.ndarray:
    """Central finite differences of ``field.velocity``."""
    grad = np.empty((len(pts), 3, 3))  # grad[:, i, j] = d u_i / d x_j
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        grad[:, :, j] = (field.velocity(pts + e) - field.velocity(pts - e)) / (2 * h)
    return np.stack([grad[:, 2, 1] - grad[:, 1, 2], grad[:, 0, 2] - grad[:, 2, 0], grad[:, 1, 0] - grad[:, 0, 1]], axis=1)


def test_the_vorticity_of_the_profile_is_analytic():
    mean, radius = 30.0, 12.0
    tube = PoiseuilleTube(mean, radius)
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.uniform(-8, 8, (200, 2)), rng.uniform(0, 100, 200)])
    r = np.hypot(pts[:, 0], pts[:, 1])
    omega = tube.vorticity(pts)
    assert np.allclose(np.linalg.norm(omega, axis=1), 4 * mean * r / radius**2, rtol=1e-12)
    assert np.allclose(omega, curl(tube, pts), atol=1e-6)
    # The same profile along an oblique network piece: vorticity = curl u there too.
    a, b = np.array([3.0, -2.0, 1.0]), np.array([60.0, 40.0, 90.0])
    piece = SimpleNamespace(pieces=np.array([[a, b]]), piece_edge=np.array([0]), piece_radius=np.array([[9.0, 9.0]]))
    field = NetworkFlow(piece, np.array([5000.0]))
    _, t, rho, _ = field.locate(a + rng.uniform(0.2, 0.8, (200, 1)) * (b - a) + rng.uniform(-4, 4, (200, 3)))
    pts = a + t[:, None] * (b - a) + rho
    inside = np.linalg.norm(rho, axis=1) < 8.5
    assert np.allclose(field.vorticity(pts[inside]), curl(field, pts[inside]), atol=1e-6)
    speed = 5000.0 / (math.pi * 81.0)
    assert np.allclose(
        np.linalg.norm(field.vorticity(pts), axis=1), 4 * speed * np.linalg.norm(rho, axis=1) / 81.0, rtol=1e-12
    )


def test_the_network_field_carries_each_edge_flow_through_its_cross_section():
    nodes, edges, radius, length, inlets, outlets = murray_tree(np.random.default_rng(3), 3)
    sol = solve_network(nodes, edges, radius, length, inlets, outlets, inlet_flow=6e5)
    field = NetworkFlow(as_network(nodes, edges, radius, length, inlets, outlets), sol.flow)
    n_rings, n_angles = 16, 7
    s = (np.arange(n_rings) + 0.5) / n_rings
    phi = 2 * np.pi * np.arange(n_angles) / n_angles
    for e, (i, j) in enumerate(edges):
        axis = (nodes[j] - nodes[i]) / length[e]
        u1 = np.cross(axis, [0.3, 0.5, 0.8])
        u1 /= np.linalg.norm(u1)
        u2 = np.cross(axis, u1)
        r = radius[e] * np.sqrt(s)[:, None, None]
        disc = 0.5 * (nodes[i] + nodes[j]) + r * (np.cos(phi)[:, None] * u1 + np.sin(phi)[:, None] * u2)
        disc = disc.reshape(-1, 3)
        assert np.all(field.locate(disc)[0] == e)  # the disc lies in this edge's piece alone
        flux = (field.velocity(disc) @ axis).mean() * math.pi * radius[e] ** 2
        assert flux == pytest.approx(sol.flow[e], rel=1e-9)
    assert np.all(field.velocity(nodes[outlets] + 1e3) == 0.0)  # zero outside every piece


def orbit(h0: float, dt: float, steps: int = 60):
    """A noise-free swimmer in the plane ``y = 0`` through the axis of a tube of Poiseuille flow
    (``u_max = 8 v_sp``), started where ``H = h0`` (``H`` of the test below); returns ``H``, the
    unwrapped angle ``psi`` of ``p`` to the flow axis and ``x`` at each control step."""
    radius, v_sp, u_max = 20.0, 100.0, 800.0
    kappa = u_max / (2 * v_sp)
    x0 = radius * math.sqrt((h0 + 1) / kappa) * 0.999 if h0 < 1 else radius * math.sqrt((h0 - 1) / kappa) * 1.001
    psi0 = math.acos(h0 - kappa * (x0 / radius) ** 2)
    sim = Simulator(
        Scene(StraightVessel(radius, 3000.0), grid_fine=2.0),
        RobotParams(v_sp=v_sp, noise=False, dt=dt),
        flow=PoiseuilleTube(u_max / 2, radius),
    )
    sim.reset([[x0, 0.0, 10.0]], [[math.sin(psi0), 0.0, math.cos(psi0)]])
    h, psi, x = [], [], []
    for _ in range(steps):
        assert not sim.step(np.zeros((1, 2)))[0]
        p = sim.ori[0]
        h.append(p[2] + kappa * (sim.pos[0, 0] / radius) ** 2)
        psi.append(math.atan2(p[0], p[2]))
        x.append(sim.pos[0, 0])
    assert abs(sim.pos[0, 1]) < 1e-12 and abs(sim.ori[0, 1]) < 1e-12  # stays in its plane
    return np.array(h), np.unwrap(psi), np.array(x)


def test_a_swimmer_in_a_tube_follows_zottl_starks_swinging_and_tumbling_orbits():
    """``dp/dt = (1/2) omega x p`` with ``u = u_max (1 - r^2/R^2) e_z``: in the plane ``y = 0``,
    ``p = (sin psi, 0, cos psi)`` turns at ``psi' = u_max x / R^2`` while ``x' = v_sp sin psi``, so
    ``sin psi dpsi = (u_max / (v_sp R^2)) x dx`` and ``H = cos psi + (u_max / (2 v_sp)) x^2 / R^2``
    is conserved. ``H < 1``: ``psi`` never reaches 0, it swings about upstream (``psi = pi``) while
    ``x`` crosses the axis; ``H > 1``: ``x`` never reaches 0 and ``psi`` tumbles through every
    angle (the separatrix ``H = 1`` runs through the saddle ``x = 0, psi = 0``)."""
    for h0 in (0.0, 0.9, 1.1, 1.5):
        h, psi, x = orbit(h0, 0.001)
        h_fine, _, _ = orbit(h0, 0.0005, steps=60)
        drift, drift_fine = np.abs(h - h0).max(), np.abs(h_fine - h0).max()
        assert drift < 0.1
        assert 1.6 < drift / drift_fine < 2.4  # first-order integration error, nothing else
        if h0 < 1:
            assert x.min() < 0 < x.max()
            assert psi.max() - psi.min() < 2 * np.pi
            assert np.all(np.cos(psi) <= h0 + drift)  # cos psi = H - kappa x^2: never along the flow
        else:
            assert np.all(x > 0)
            assert psi.max() - psi.min() > 4 * np.pi  # at least two full turns


def test_the_lookup_grid_locates_every_point_as_the_full_scan():
    """The piece lookup of a network field scores only its grid cell's pieces: on random points
    everywhere in (and past) a tapering, curved 3-generation tree, at and around its junctions
    and just inside and outside each tube's surface, the cell lists the piece the full scan picks
    and the answer is the scan's bit for bit."""
    tree = bifurcating_tree(generations=3, root_radius=20.0, min_radius=8.0, root_length=50.0, bend=0.15, bend_points=3)
    rng = np.random.default_rng(5)
    edge_flow = rng.uniform(-2e4, 2e4, len(tree.edges))
    field = NetworkFlow(tree, edge_flow)
    low, high = tree.bounds()
    junctions = tree.nodes[tree.degree >= 2]
    a, b = tree.pieces[:, 0], tree.pieces[:, 1]
    k = rng.integers(len(a), size=4000)
    axis = a[k] + rng.uniform(-0.1, 1.1, (4000, 1)) * (b[k] - a[k])
    direction = rng.normal(size=(4000, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    surface = axis + direction * tree.piece_radius[k].max(axis=1)[:, None] * rng.uniform(0.97, 1.03, (4000, 1))
    pts = np.concatenate(
        [
            rng.uniform(low - 30.0, high + 30.0, (20_000, 3)),
            (junctions + rng.normal(0.0, 8.0, (300, *junctions.shape))).reshape(-1, 3),
            surface,
        ]
    )
    grid, scan = np.empty((len(pts), 6)), np.empty((len(pts), 6))
    listed = np.empty(len(pts), np.bool_)
    _grid_against_scan(field.params, pts, grid, scan, listed)
    np.testing.assert_array_equal(grid, scan)
    assert listed.all()  # every winner is in its cell's list
    inside = scan[:, 0] >= 0
    assert 0.2 < inside.mean() < 0.9 and len(np.unique(scan[inside, 0])) == len(tree.pieces)
    np.testing.assert_array_equal(field.locate(pts)[0], scan[:, 0].astype(np.int64))


@njit
def _grid_against_scan(fp, pts, grid, scan, listed):
    g = 1 + int(fp[0]) * PIECE_WIDTH
    for i in range(pts.shape[0]):
        x, y, z = pts[i, 0], pts[i, 1], pts[i, 2]
        grid[i, 0], grid[i, 1], grid[i, 2], grid[i, 3], grid[i, 4], grid[i, 5] = locate_piece(fp, x, y, z)
        scan[i, 0], scan[i, 1], scan[i, 2], scan[i, 3], scan[i, 4], scan[i, 5] = locate_piece_scan(fp, x, y, z)
        listed[i] = scan[i, 0] < 0
        c = grid_cell(fp, g, x, y, z)
        if c >= 0:
            items, first, end = grid_pieces(fp, g, c)
            for k in range(first, end):
                listed[i] |= int(fp[items + k]) == scan[i, 0]
