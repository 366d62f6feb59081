"""Smoke multiruns over every experiment config, and figures drawn from saved data only."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import open_dict

from microbot_rl.cli import reproduce
from tests.test_training import CONF

ROOT = Path(CONF).parent
TINY_FIGURES = [
    "++params.n_robots=2",
    "++params.steps=8",
    "++params.path_steps=8",
    "++params.lattice_steps=8",
    "++params.max_steps=8",
    "++params.map_points=5",
    "++params.length=80",
    "++params.map_seeds=[3001,3002]",
    "++params.oracle.resolution=1.0",
]


@pytest.fixture
def smoke_policy(smoke_policy_dir: Path) -> Path:
    return smoke_policy_dir


def run_cli(*args: str, ok: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert (proc.returncode == 0) == ok, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def test_every_training_experiment_runs_in_a_smoke_multirun(tmp_path):
    conf = ROOT / "conf" / "experiment"
    every = sorted(p.stem for p in conf.glob("*.yaml")) + [
        f"ablation/{p.stem}" for p in sorted((conf / "ablation").glob("*.yaml"))
    ]
    # a link warm-started from an ablation run needs that run trained first (its weights are
    # not shipped): tests/test_policy_safety.py checks that it says so
    after_ablation = {e for e in every if "init_from: ${paths.root}/results/ablation/" in (conf / f"{e}.yaml").read_text()}
    assert {"ablation/vessels_robust_heldreplay2", "vessels_robust_memory_still"} <= after_ablation
    experiments = [e for e in every if e not in after_ablation]
    run_cli(
        "microbot_rl.cli.train",
        "-m",
        f"experiment={','.join(experiments)}",
        "total_timesteps=120",
        "algo.learning_starts=60",
        "algo.batch_size=16",
        "env.max_episode_steps=20",
        "algo.buffer_size=1000",
        "callbacks.eval.eval_freq=100",
        "callbacks.eval.evaluator.n_episodes=2",
        "callbacks.eval.evaluator.max_steps=5",
        "callbacks.checkpoint.save_freq=100",
        "progress_bar=false",
        f"paths.scene_dir={tmp_path / 'scenes'}",
        f"hydra.sweep.dir={tmp_path / 'sweep'}",
    )
    summaries = sorted((tmp_path / "sweep").glob("*/summary.json"))
    assert len(summaries) == len(experiments)


def test_every_figure_runs_in_a_smoke_multirun_then_plots_from_saved_data(tmp_path, smoke_policy, monkeypatch):
    figures = sorted(p.stem for p in (ROOT / "conf" / "figure").glob("*.yaml"))
    assert {"fig2", "fig3", "fig3_variants", "fig4", "fig4_variants", "lookahead", "lookahead_patrol"} <= set(figures)
    # The look-ahead studies run on validation maps, the variants beside a figure's table:
    # tested below and in tests/test_figure_variants.py.
    figures = ["fig2", "fig3", "fig4"]
    out = tmp_path / "results"
    run_cli(
        "microbot_rl.cli.reproduce",
        "-m",
        f"figure={','.join(figures)}",
        "stage=all",
        f"policy_dir={smoke_policy}",
        f"out_dir={out}/" + "${figure_name}",
        f"paths.scene_dir={tmp_path / 'scenes'}",
        f"hydra.sweep.dir={tmp_path / 'sweep'}",
        *TINY_FIGURES,
    )
    for fig in figures:
        assert (out / fig / "metrics.csv").is_file()
        assert (out / fig / f"{fig}.png").is_file() and (out / fig / f"{fig}.pdf").is_file()
    # Moving RBCs, on the still cases' maps, side by side with them.
    import pandas as pd

    for fig, case, still, metric in (
        ("fig3", "R25_f10_moving", "R25_f10", "success_fraction"),
        ("fig4", "f10_moving", "f10_learned", "elevation_speed_ratio"),
    ):
        table = pd.read_csv(out / fig / "metrics.csv").set_index("case")
        row = table.loc[case]
        assert row.rbc_motion and not table.loc[still].rbc_motion and row.still_case == still
        assert row[f"{metric}_still"] == pytest.approx(table.loc[still, metric], abs=1e-4)
        assert row[f"{metric}_change"] == pytest.approx(row[metric] - row[f"{metric}_still"], abs=1e-3)
        records = [json.loads((out / fig / "cases" / f"{c}.json").read_text()) for c in (case, still)]
        assert records[0]["worlds"] == records[1]["worlds"]
        assert records[0]["rbc_motion"]["enabled"] and not records[1]["rbc_motion"]["enabled"]
    # The drawn trajectories and RBCs name the map they belong to: the first of the case's.
    for fig in ("fig3", "fig4"):
        for name in ("trajectories", "rbcs"):
            drawn = pd.read_csv(out / fig / "plot_data" / f"{name}.csv")
            assert set(drawn.map_seed) == {3001}, (fig, name)
    # Aggregating and plotting again must not simulate anything.
    import microbot_rl.world.simulator

    def no_simulation(*a, **k):
        raise AssertionError("a plot or an aggregation simulated")

    monkeypatch.setattr(microbot_rl.world.simulator.Simulator, "step", no_simulation)
    for fig in figures:
        (out / fig / f"{fig}.png").unlink()
        (out / fig / "metrics.csv").unlink()
        GlobalHydra.instance().clear()
        with initialize_config_dir(config_dir=CONF, version_base="1.3"):
            cfg = compose("reproduce", overrides=[f"figure={fig}", *TINY_FIGURES])
        with open_dict(cfg):
            cfg.paths.root = str(ROOT)
            cfg.out_dir = str(out / fig)
            cfg.paths.scene_dir = str(tmp_path / "scenes")
        for stage in ("aggregate", "plot"):
            cfg.stage = stage
            reproduce.run(cfg)
        assert (out / fig / f"{fig}.png").is_file() and (out / fig / "metrics.csv").is_file()


def test_each_figure_uses_its_own_policy():
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        dirs = {
            f: compose("reproduce", overrides=[f"figure={f}"])._get_node("policy_dir")._value()
            for f in ("fig2", "fig3", "fig4", "fig5")
        }
    assert dirs["fig2"].endswith("results/policies/freespace")
    assert dirs["fig3"] == dirs["fig4"] and dirs["fig3"].endswith("vessels_robust_memory_still")
    assert dirs["fig5"].endswith("results/policies/vessels_robust")  # the memoryless critic, as the paper's


def test_a_failing_case_keeps_the_others_and_is_reported(tmp_path, smoke_policy):
    # The failing case comes first: the sweep goes on with the others.
    sweep = run_cli(
        "microbot_rl.cli.reproduce",
        "-m",
        "figure=fig4",
        "stage=compute",
        "case=f0_learned,f0_direct",
        "policy_dir=/nonexistent",
        f"out_dir={tmp_path / 'fig4'}",
        f"paths.scene_dir={tmp_path / 'scenes'}",
        f"hydra.sweep.dir={tmp_path / 'sweep'}",
        *TINY_FIGURES,
    )
    assert "case f0_learned FAILED" in sweep.stdout
    proc = run_cli(
        "microbot_rl.cli.reproduce", "figure=fig4", "stage=aggregate", f"out_dir={tmp_path / 'fig4'}", *TINY_FIGURES, ok=False
    )
    cases = tmp_path / "fig4" / "cases"
    assert (cases / "f0_direct.done").is_file()
    assert "not exist" in (cases / "f0_learned.failed").read_text()
    # The reason itself is printed, not only where it was written.
    assert "case f0_learned failed: CheckpointError: policy weights /nonexistent/policy.safetensors" in proc.stdout


def test_invalid_inputs_keep_a_case_s_previous_results(tmp_path, smoke_policy):
    out = tmp_path / "fig4"
    scenes = tmp_path / "scenes"
    common = [
        "microbot_rl.cli.reproduce",
        "figure=fig4",
        "stage=compute",
        "case=f0_learned",
        f"out_dir={out}",
        f"paths.scene_dir={scenes}",
        *TINY_FIGURES,
    ]
    run_cli(*common, f"policy_dir={smoke_policy}")
    before = (out / "cases" / "f0_learned.traj.csv").read_bytes()
    proc = run_cli(*common, "policy_dir=/nonexistent", ok=False)
    assert "policy weights /nonexistent/policy.safetensors do not exist" in proc.stdout
    assert (out / "cases" / "f0_learned.traj.csv").read_bytes() == before
    assert (out / "cases" / "f0_learned.json").is_file()


@pytest.mark.parametrize(
    "figure, override",
    [
        ("fig3", "++cases.R50_f10.raduis=50"),
        ("fig4", "++cases.f0_direct.controler=direct"),
        ("fig3", "++cases.free.kind=spiral"),
    ],
)
def test_a_misspelt_or_unknown_case_key_fails_naming_it(tmp_path, figure, override):
    case = override.split(".")[1]
    proc = run_cli(
        "microbot_rl.cli.reproduce",
        f"figure={figure}",
        "stage=compute",
        f"case={case}",
        override,
        f"out_dir={tmp_path / figure}",
        ok=False,
    )
    key = override.removeprefix("++").split("=")[0]
    assert f"{key} = " in proc.stderr + proc.stdout


def test_redrawing_a_figure_from_its_plot_data_gives_the_same_bytes(tmp_path):
    """The committed plot inputs redraw the committed figure on a fresh clone, and figures
    carry no creation date, so redrawing leaves git clean."""
    import shutil

    for fig in ("fig3", "fig4"):
        src = ROOT / "results" / fig
        if not (src / "plot_data").is_dir():
            pytest.skip(f"results/{fig}/plot_data is not committed yet")
        out = tmp_path / fig
        shutil.copytree(src, out)
        GlobalHydra.instance().clear()
        with initialize_config_dir(config_dir=CONF, version_base="1.3"):
            cfg = compose("reproduce", overrides=[f"figure={fig}", "stage=plot"])
        with open_dict(cfg):
            cfg.out_dir = str(out)
        reproduce.run(cfg)
        first = (out / f"{fig}.png").read_bytes(), (out / f"{fig}.pdf").read_bytes()
        reproduce.run(cfg)
        assert ((out / f"{fig}.png").read_bytes(), (out / f"{fig}.pdf").read_bytes()) == first
        assert first[0] == (src / f"{fig}.png").read_bytes()


def test_lookahead_selection_runs_on_validation_maps_and_marks_one_choice_per_vessel(tmp_path, smoke_policy):
    out = tmp_path / "lookahead"
    run_cli(
        "microbot_rl.cli.reproduce",
        "figure=lookahead",
        "stage=all",
        f"policy_dir={smoke_policy}",
        f"out_dir={out}",
        f"paths.scene_dir={tmp_path / 'scenes'}",
        "++params.n_robots=2",
        "++params.path_steps=6",
        "++params.length=60",
        "++params.map_seeds=[2000]",
        "++cases.R12_ds13.map_seeds=[2000]",
        "++cases.R12_ds20.map_seeds=[2000]",
        "++cases.R12_ds30.map_seeds=[2000]",
    )
    import pandas as pd

    table = pd.read_csv(out / "metrics.csv")
    assert table.groupby("vessel").chosen.sum().eq(1).all()
    assert set(table.d_s) == {13.0, 15.0, 20.0, 30.0}
    # Figure maps are refused for a validation study.
    proc = run_cli(
        "microbot_rl.cli.reproduce",
        "figure=lookahead",
        "stage=compute",
        "case=R50_ds20",
        "++params.map_seeds=[3000]",
        f"policy_dir={smoke_policy}",
        f"out_dir={out}",
        ok=False,
    )
    assert "map seeds in [2000, 2999]" in proc.stdout
    patrol = tmp_path / "lookahead_patrol"
    run_cli(
        "microbot_rl.cli.reproduce",
        "figure=lookahead_patrol",
        "stage=all",
        f"policy_dir={smoke_policy}",
        f"out_dir={patrol}",
        f"paths.scene_dir={tmp_path / 'scenes'}",
        "++params.n_robots=2",
        "++params.max_steps=6",
        "++params.map_seeds=[2000]",
        "case=f0_ds8",
    )
    assert pd.read_csv(patrol / "metrics.csv").d_s.tolist() == [8.0]


def test_recovery_selection_marks_one_rule_for_every_vessel_and_runs_each_rule_it_names(tmp_path, smoke_policy):
    import pandas as pd

    out = tmp_path / "recovery"
    cases = ["R12_none", "R12_sensed15", "R50_none", "R50_sensed15"]
    run_cli(
        "microbot_rl.cli.reproduce",
        "-m",
        "figure=recovery",
        "stage=compute",
        f"case={','.join(cases)}",
        f"policy_dir={smoke_policy}",
        f"out_dir={out}",
        f"paths.scene_dir={tmp_path / 'scenes'}",
        f"hydra.sweep.dir={tmp_path / 'sweep'}",
        "++params.n_robots=2",
        "++params.path_steps=40",
        "++params.length=60",
        "++params.map_seeds=[2000]",
        "++cases.R12_none.map_seeds=[2001]",
        "++cases.R12_sensed15.map_seeds=[2001]",
    )
    run_cli("microbot_rl.cli.reproduce", "figure=recovery", "stage=aggregate", f"out_dir={out}")
    run_cli("microbot_rl.cli.reproduce", "figure=recovery", "stage=plot", f"out_dir={out}")
    table = pd.read_csv(out / "metrics.csv")
    assert set(table.rule) == {"none", "sensed15"} and set(table.vessel) == {"R12", "R50"}
    assert table.groupby("vessel").chosen.sum().eq(1).all()
    assert table[table.chosen].rule.nunique() == 1  # one rule for every vessel
    assert (out / "recovery.png").is_file()
    import json

    rec = json.loads((out / "cases" / "R12_sensed15.json").read_text())
    assert rec["spec"]["recovery"] == {"mode": "sensed", "window": 15}  # the case's own keys
