"""Smoke multiruns over every experiment config, and figures drawn from saved data only."""

import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import open_dict

from microbot_rl.cli import reproduce
from tests.test_training import CONF, smoke_cfg

ROOT = Path(CONF).parent
TINY_FIGURES = [
    "++params.n_robots=2", "++params.steps=8", "++params.path_steps=8",
    "++params.lattice_steps=8", "++params.max_steps=8", "++params.map_points=5",
]  # fmt: skip


@pytest.fixture(scope="module")
def smoke_policy(tmp_path_factory) -> Path:
    from microbot_rl.nav.training import train

    tmp = tmp_path_factory.mktemp("policy")
    train(smoke_cfg(tmp, "ship=true", f"ship_dir={tmp / 'ship'}"), tmp / "run")
    return tmp / "ship"


def run_cli(*args: str, ok: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=900)  # fmt: skip
    assert (proc.returncode == 0) == ok, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def test_every_training_experiment_runs_in_a_smoke_multirun(tmp_path):
    experiments = sorted(p.stem for p in (ROOT / "conf" / "experiment").glob("*.yaml"))
    run_cli(
        "microbot_rl.cli.train", "-m", f"experiment={','.join(experiments)}",
        "total_timesteps=120", "algo.learning_starts=60", "algo.batch_size=16",
        "env.max_episode_steps=20", "algo.buffer_size=1000", "callbacks.eval.eval_freq=100",
        "callbacks.eval.evaluator.n_episodes=2", "callbacks.eval.evaluator.max_steps=5",
        "callbacks.checkpoint.save_freq=100", "progress_bar=false",
        f"paths.scene_dir={tmp_path / 'scenes'}",
        f"hydra.sweep.dir={tmp_path / 'sweep'}",
    )  # fmt: skip
    summaries = sorted((tmp_path / "sweep").glob("*/summary.json"))
    assert len(summaries) == len(experiments)


def test_every_figure_runs_in_a_smoke_multirun_then_plots_from_saved_data(
    tmp_path, smoke_policy, monkeypatch
):
    figures = sorted(p.stem for p in (ROOT / "conf" / "figure").glob("*.yaml"))
    assert figures == ["fig2", "fig3", "fig4"]
    out = tmp_path / "results"
    run_cli(
        "microbot_rl.cli.reproduce", "-m", f"figure={','.join(figures)}", "stage=all",
        f"policy_dir={smoke_policy}", f"out_dir={out}/" + "${figure_name}",
        f"paths.scene_dir={tmp_path / 'scenes'}", f"hydra.sweep.dir={tmp_path / 'sweep'}",
        *TINY_FIGURES,
    )  # fmt: skip
    for fig in figures:
        assert (out / fig / "metrics.csv").is_file()
        assert (out / fig / f"{fig}.png").is_file() and (out / fig / f"{fig}.pdf").is_file()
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
        dirs = {f: compose("reproduce", overrides=[f"figure={f}"])._get_node("policy_dir")._value()
                for f in ("fig2", "fig3", "fig4")}  # fmt: skip
    assert dirs["fig2"].endswith("results/policies/freespace")
    assert dirs["fig3"] == dirs["fig4"] and dirs["fig3"].endswith("vessels_finetune")


def test_a_failing_case_keeps_the_others_and_is_reported(tmp_path, smoke_policy):
    proc = run_cli(
        "microbot_rl.cli.reproduce", "-m", "figure=fig4", "stage=compute",
        "case=f0_direct,f0_learned", "policy_dir=/nonexistent", f"out_dir={tmp_path / 'fig4'}",
        f"paths.scene_dir={tmp_path / 'scenes'}", f"hydra.sweep.dir={tmp_path / 'sweep'}",
        *TINY_FIGURES, ok=False,
    )  # fmt: skip
    cases = tmp_path / "fig4" / "cases"
    assert (cases / "f0_direct.done").is_file()
    assert "does not exist" in (cases / "f0_learned.failed").read_text()
    assert "f0_learned FAILED" in proc.stdout
