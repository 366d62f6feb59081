"""The network figure: its table, the time-optimal reference as a physical bound, the phase
diagram drawn from the table, the 3-D view of a network case, and the full config's cases."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from omegaconf import open_dict

from microbot_rl.cli import reproduce
from microbot_rl.experiments import fig_network
from microbot_rl.experiments.cases import parse_case
from microbot_rl.experiments.plot_style import plt
from microbot_rl.world.maps import placed_map
from microbot_rl.world.spec import SEED_BANDS
from tests.helpers import compose_cfg

#: One network, two robots, one flow, no RBCs: the learned (shipped policy), direct and oracle cases.
TINY = [
    "figure=fig_network",
    "++params.map_seeds=[3000]",
    "++params.n_robots=2",
    "++params.mean_flows=[0.5]",
    "++params.max_steps=45",
]
TINY_CASES = ("learned_h0", "direct_h0", "oracle_h0")
#: A 26-connected grid path is up to ~13 % longer than the straight line, so the grid optimum may
#: exceed the true one by that much; a start snapped to its voxel adds under 1 %.
GRID_SLACK = 1.0 / 1.13 - 0.01


def tiny_cfg(tmp_path, *overrides: str):
    cfg = compose_cfg("reproduce", tmp_path, [*TINY, *overrides])
    with open_dict(cfg):
        cfg.out_dir = str(tmp_path / "fig_network")
        cfg.cases = {k: cfg.cases[k] for k in TINY_CASES}
        cfg.params.reference_dir = str(tmp_path / "scenes" / "time_optimal")
    return cfg


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("fig_network")
    cfg = tiny_cfg(tmp_path)
    reproduce.run(cfg)
    return tmp_path, cfg


def test_tiny_run_writes_the_table_and_no_robot_beats_the_time_optimum(tiny_run):
    tmp_path, _ = tiny_run
    out = tmp_path / "fig_network"
    metrics = pd.read_csv(out / "metrics.csv")
    for metric in fig_network.METRICS:
        assert {metric, f"{metric}_ci_low", f"{metric}_ci_high"} <= set(metrics.columns)
    assert {"controller", "policy", "rbc_fraction", "mean_flow", "direction", "n_networks", "n_robots"} <= set(metrics)
    assert sorted(metrics.case.unique()) == sorted(TINY_CASES)
    assert set(metrics.direction) == set(fig_network.DIRECTIONS) and set(metrics.mean_flow) == {0.5}
    assert (out / "fig_network.png").is_file() and (out / "plot_data" / "trajectories.csv").is_file()
    # The physics: every arrived robot took at least the time-optimal reference (within its grid error).
    robots = pd.concat([pd.read_csv(out / "cases" / f"{c}.robots.csv").assign(case=c) for c in TINY_CASES])
    arrived = robots[robots.arrived]
    assert len(arrived) >= 2, "the downstream delivery should be reached within 45 steps"
    assert np.all(np.isfinite(robots.optimum_time)) and np.all(robots.optimum_time > 0)
    ratio = arrived.time / arrived.optimum_time
    assert ratio.min() >= GRID_SLACK, arrived.assign(ratio=ratio)
    # The same seeds for every controller: the same starts, hence the same references.
    refs = robots.groupby(["map_seed", "mean_flow", "direction"]).optimum_time.nunique()
    assert (refs == 1).all()
    # Upstream is slower than downstream in the same flow (its reference too).
    ref = robots.groupby("direction").optimum_time.first()
    assert ref["upstream"] > ref["downstream"]


def test_a_missing_learned_policy_is_skipped_with_a_warning(tmp_path, caplog):
    cfg = tiny_cfg(tmp_path)
    with open_dict(cfg):
        cfg.cases = {"network_h0": cfg.cases.get("network_h0") or {"rbc_fraction": 0.0, "learned": "network"}}
        cfg.params.learned_policies.network = "no_such_policy"
    spec = parse_case("network_h0", cfg.cases.network_h0, fig_network.CASE)
    assert fig_network.compute_case("network_h0", spec, cfg)
    assert "no_such_policy" in caplog.text and "skipped" in caplog.text
    assert not list((tmp_path / "fig_network").glob("cases/network_h0.*"))


def test_the_phase_diagram_shows_the_table_s_success_in_its_cells():
    """Drawn from a table whose success differs in every cell: each number written in the heat
    map sits at its flow (column) and hematocrit (row) and equals the table's success."""
    rng = np.random.default_rng(0)
    flows, fracs = [0.0, 0.25, 0.5, 1.0], [0.0, 0.1, 0.2]
    rows = [
        {"controller": c, "policy": p, "direction": d, "mean_flow": f, "rbc_fraction": h, "success_fraction": rng.uniform()}
        for c, p in (("learned", "zero_shot"), ("learned", "network"), ("direct", None))
        for d in fig_network.DIRECTIONS
        for f in flows
        for h in fracs
    ]
    metrics = pd.DataFrame(rows)
    for direction in fig_network.DIRECTIONS:
        table = fig_network.phase_table(metrics, direction, "zero_shot")
        fig, ax = plt.subplots()
        fig_network.draw_phase(ax, table, direction)
        drawn = {(round(t.get_position()[0]), round(t.get_position()[1])): t.get_text() for t in ax.texts}
        plt.close(fig)
        assert len(drawn) == len(flows) * len(fracs)
        own = metrics[(metrics.policy == "zero_shot") & (metrics.direction == direction)]
        for r in own.itertuples():
            assert drawn[(flows.index(r.mean_flow), fracs.index(r.rbc_fraction))] == f"{r.success_fraction:.2f}"


def test_the_view_draws_a_network_case_s_lumen(tiny_run):
    from microbot_rl.experiments.view import write_case_html

    tmp_path, cfg = tiny_run
    view = compose_cfg("view", tmp_path, [*TINY, "case=learned_h0"])
    with open_dict(view):
        view.out_dir = cfg.out_dir
        view.paths.scene_dir = cfg.paths.scene_dir
        view.out = str(tmp_path / "view.html")
    html = write_case_html(view).read_text()
    assert "vessel lumen" in html and "robot 0" in html and "path" in html


@pytest.mark.slow
def test_the_full_figure_config_runs_every_network_flow_and_direction(tmp_path):
    """The committed config: 4 controllers (two learned policies) at 0, 10, 20 %, each on the
    same 5 figure networks, the RBCs packed where sequential addition cannot reach; the maps
    placed reach their fraction and leave every start and goal free."""
    cfg = compose_cfg("reproduce", tmp_path, ["figure=fig_network"])
    p = cfg.params
    assert list(p.mean_flows) == [0.0, 0.25, 0.5, 1.0] and int(p.n_robots) == 20
    lo, hi = SEED_BANDS["figure"]
    assert len(p.map_seeds) >= 5 and all(lo <= s <= hi for s in p.map_seeds)
    specs = {n: parse_case(n, cfg.cases[n], fig_network.CASE) for n in cfg.cases}
    kinds = {(s.controller, s.policy_name(), s.rbc_fraction) for s in specs.values()}
    assert kinds == {(c, pol, h) for c, pol in fig_network_controllers() for h in (0.0, 0.1, 0.2)}
    # the flow remap for the policies trained without flow; the network policy learnt the flow itself
    assert all(s.remap == (s.controller == "learned" and s.learned != "network") for s in specs.values())
    worlds = {}
    for name, spec in specs.items():
        missing = fig_network.missing_policy(name, spec, cfg)
        if missing is not None:
            assert spec.learned != "zero_shot", name  # the figure policy is shipped
            continue
        inputs = fig_network.resolve_network_case(name, spec, cfg)
        assert inputs.physics.noise and inputs.n_robots == 20
        worlds.setdefault(spec.rbc_fraction, []).append(inputs.worlds)
    for frac, lists in worlds.items():
        assert all(w == lists[0] for w in lists), frac  # the same maps for every controller
        assert all(w.placement == ("packed" if frac > 0 else "sequential") for w in lists[0])
    for world in worlds[0.2][0][:2]:
        scene = placed_map(world, str(tmp_path / "scenes"))
        assert scene.rbc_fraction() == pytest.approx(0.2, abs=0.01)
        for d in fig_network.deliveries(scene, p, world.seed):
            assert not scene.blocked(np.array([d.start, d.goal])).any()
            assert d.route_length > 50.0


def fig_network_controllers() -> set[tuple[str, str | None]]:
    return {("learned", "zero_shot"), ("learned", "no_memory"), ("learned", "network"), ("direct", None), ("oracle", None)}


def test_the_results_page_writes_the_phase_diagram_from_the_table(tmp_path):
    """Once the table exists, the page's phase diagram gives each cell's success and interval."""
    import shutil
    from pathlib import Path

    from microbot_rl.experiments.results_page import readme_summary, results_page

    root = Path(__file__).resolve().parents[1] / "results"
    shutil.copytree(
        root, tmp_path / "results", ignore=shutil.ignore_patterns("policies", "movies", "scenes", "*.png", "*.pdf")
    )
    rng = np.random.default_rng(1)
    rows = []
    for d in fig_network.DIRECTIONS:
        for h in (0.0, 0.1, 0.2):
            for f in (0.0, 0.25, 0.5, 1.0):
                s = round(float(rng.uniform(0.1, 0.9)), 4)
                rows.append(
                    {"controller": "learned", "policy": "zero_shot", "direction": d, "rbc_fraction": h, "mean_flow": f}
                    | {"success_fraction": s, "success_fraction_ci_low": s - 0.05, "success_fraction_ci_high": s + 0.05}
                    | {"time_over_optimum": 1.5, "n_networks": 5, "n_robots": 20}
                )
    table = pd.DataFrame(rows)
    example = (table.direction == "downstream") & (table.rbc_fraction == 0.1) & (table.mean_flow == 0.5)
    table = pd.concat([table, table[example].assign(controller="oracle", policy=None)], ignore_index=True)
    (tmp_path / "results" / "fig_network").mkdir(exist_ok=True)
    table.to_csv(tmp_path / "results" / "fig_network" / "metrics.csv", index=False)
    page = results_page(tmp_path / "results")
    for d in fig_network.DIRECTIONS:
        lines = page.split(f"| {d}: hematocrit / mean flow |")[1].split("\n\n")[0].splitlines()[2:]
        assert len(lines) == 3
        for line, h in zip(lines, (0.0, 0.1, 0.2), strict=True):
            cells = [c.strip() for c in line.strip("|").split("|")]
            own = table[(table.direction == d) & (table.rbc_fraction == h) & (table.controller == "learned")]
            want = [
                f"{r.success_fraction:.2f} [{r.success_fraction_ci_low:.2f}, {r.success_fraction_ci_high:.2f}]"
                for r in own.itertuples()
            ]
            assert cells == [f"{100 * h:.0f} %", *want]
    row = table[(table.direction == "downstream") & (table.rbc_fraction == 0.1) & (table.mean_flow == 0.5)].iloc[0]
    assert f"| learned success, downstream, 0.5 v_sp, 10 % RBCs | — | {row.success_fraction:.2f} [" in readme_summary(
        tmp_path / "results"
    )


def test_movie_s5_replays_a_network_delivery_with_its_lumen(tiny_run):
    """The movie machinery on the network figure's plot data: one panel, the network's map
    rebuilt (no saved position inside its wall), the lumen drawn, the robots moving."""
    from microbot_rl.experiments import movies
    from microbot_rl.nav.render import piece_surfaces

    tmp_path, cfg = tiny_run
    tiny = ["params.frames=4", "params.hold_s=0", "++cases.S5.size=[320,192]", "cases.S5.panels=[learned_h0]"]
    movie = compose_cfg("reproduce", tmp_path, ["figure=movie_network", *tiny, "cases.S5.titles=[no RBCs]"])
    with open_dict(movie):
        movie.out_dir = str(tmp_path / "movie")
        movie.params.data_dir = str(tmp_path)
        movie.paths.scene_dir = cfg.paths.scene_dir
    spec = parse_case("S5", movie.cases.S5, movies.MovieCase)
    (panel,) = movies.build_panels("S5", spec, movie)
    assert panel.world.vessel.label().startswith("tree_g3_seed3000") and panel.path is not None
    assert len(piece_surfaces(panel.scene.vessel)) == len(panel.scene.vessel.pieces) == 15
    assert movies.compute_case("S5", spec, movie)
    frames = movies.read_movie(tmp_path / "movie" / "S5.mp4")
    assert frames.shape == (4, 192, 320, 3)
    assert np.abs(frames[-1].astype(int) - frames[0].astype(int)).max() > 60


def test_a_cached_reference_is_recomputed_for_other_rbcs_on_the_same_spec(tmp_path, monkeypatch):
    """The reference cache keys on the map's RBCs as well as its spec: a map placed anew (other
    placement code, same spec) never reuses a reference computed around other RBCs."""
    from microbot_rl.world.flow import UNIFORM_FLOW
    from microbot_rl.world.scene import Scene
    from microbot_rl.world.spec import WorldSpec
    from microbot_rl.world.vessel import StraightVessel

    calls = []
    monkeypatch.setattr(fig_network, "reference_time", lambda *args: calls.append(args) or 1.0 + len(calls))
    spec = WorldSpec(StraightVessel(12.0, 40.0), 0.0, 3000)
    here = Scene(spec.vessel, [[0.0, 0.0, 20.0]], [[0.0, 0.0, 1.0]], [1.5], spec=spec)
    moved = Scene(spec.vessel, [[0.0, 3.0, 20.0]], [[0.0, 0.0, 1.0]], [1.5], spec=spec)
    start, goal = np.array([0.0, 0.0, 2.0]), np.array([0.0, 0.0, 38.0])
    delivery = fig_network.Delivery("downstream", np.stack([start, goal]), start, goal, (start - 12.0, goal + 12.0))
    kwargs = {"delivery": delivery, "tolerance": 3.0, "resolution": 1.0, "reach": 1}

    def ask(scene):
        return fig_network.cached_reference(tmp_path, spec, UNIFORM_FLOW, None, scene, 1.0, **dict(kwargs))

    assert ask(here) == ask(here) == 2.0 and len(calls) == 1  # the second read is the cache's
    assert ask(moved) == 3.0 and len(calls) == 2


def test_an_arrival_where_the_reference_found_no_way_has_no_time_ratio():
    """A Brownian robot may pass where the noise-free reference finds no way (infinite): its time
    over the reference is missing, not 0, and the network's mean is over referenced arrivals."""
    robots = pd.DataFrame(
        {
            "case": "learned_h10",
            "map_seed": [3000, 3000, 3001, 3001],
            "mean_flow": 1.0,
            "direction": "downstream",
            "robot": [0, 1, 0, 1],
            "arrived": [True, False, True, True],
            "time": [2.0, 8.0, 3.0, 4.0],
            "travelled": 100.0,
            "route_length": 90.0,
            "optimum_time": [np.inf, np.inf, 1.0, 1.0],
        }
    )
    nets = fig_network.per_network(robots).set_index("map_seed")
    assert np.isnan(nets.loc[3000, "time_over_optimum"]) and nets.loc[3000, "success_fraction"] == 0.5
    assert nets.loc[3001, "time_over_optimum"] == 3.5
