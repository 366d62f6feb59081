"""Installed like a library: the wheel holds the configs, and every command of
``[project.scripts]`` starts, and runs a small case, from a directory outside the repository in
an environment where the package is the wheel (``make test-install``)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from pathlib import Path

import pandas as pd
import pytest

from microbot_rl.locations import CONFIG_DIR
from microbot_rl.world.scene import Scene
from tests.helpers import ROOT

PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
SCRIPTS = PROJECT["project"]["scripts"]
#: What the build reads: the package, its configs, and the files pyproject.toml names.
SOURCES = (
    "pyproject.toml",
    "setup.py",
    PROJECT["project"]["readme"],
    *PROJECT["project"]["license-files"],
    "microbot_rl",
    "conf",
)
POLICIES = ROOT / "results" / "policies"
#: Hydra commands (``--help`` lists the config groups); the others are argparse's.
HYDRA = {"microbot-train", "microbot-reproduce", "microbot-eval", "microbot-make-scene"}


def build_wheel(dest: Path) -> Path:
    """The wheel of the checkout, built offline from a copy of its sources (so the build leaves
    nothing in the checkout)."""
    src = dest / "src"
    for name in SOURCES:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
        else:
            src.mkdir(parents=True, exist_ok=True)
            shutil.copy(ROOT / name, src / name)
    pip = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q", "-w", str(dest)]
    proc = subprocess.run([*pip, str(src)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    (wheel,) = dest.glob("microbot_rl-*.whl")
    return wheel


def test_a_checkout_reads_its_top_level_conf():
    assert CONFIG_DIR == ROOT / "conf"


def test_the_wheel_holds_every_config_and_module(tmp_path: Path):
    wheel = zipfile.ZipFile(build_wheel(tmp_path))
    names = set(wheel.namelist())
    configs = {f"microbot_rl/conf/{p.relative_to(ROOT / 'conf').as_posix()}" for p in (ROOT / "conf").rglob("*.yaml")}
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "microbot_rl").rglob("*.py")}
    assert len(configs) > 40 and configs <= names, sorted(configs - names)
    assert modules <= names, sorted(modules - names)
    assert not {n for n in names if n.startswith("conf/")}  # inside the package, not a top-level 'conf'
    entry_points = wheel.read(next(n for n in names if n.endswith(".dist-info/entry_points.txt"))).decode()
    assert all(f"{name} = {target}" in entry_points for name, target in SCRIPTS.items())


# --- the installed commands -------------------------------------------------------------------


class Installed:
    """A venv outside the repository with the wheel installed (``--no-deps``); its
    dependencies come from the running venv's site-packages through a ``.pth`` file (offline,
    and that venv's editable install of the checkout stays out: its own ``.pth`` is not read)."""

    def __init__(self, base: Path) -> None:
        self.venv, self.work = base / "venv", base / "work"
        self.work.mkdir(parents=True)
        wheel = build_wheel(base / "wheel")
        subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(self.venv)], check=True, timeout=120)
        self.python = self.venv / "bin" / "python"
        purelib = subprocess.run(
            [self.python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        install = [sys.executable, "-m", "pip", "--python", str(self.python), "install", "--no-deps", "--no-index", "-q"]
        subprocess.run([*install, str(wheel)], check=True, capture_output=True, timeout=300)
        # After the install, so pip never sees (nor touches) the running venv's packages.
        shared = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
        Path(purelib, "_dependencies.pth").write_text("\n".join(sorted(shared)) + "\n")
        self.env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "NUMBA_NUM_THREADS")}
        self.env["PATH"] = f"{self.venv / 'bin'}{os.pathsep}{self.env['PATH']}"

    def run(self, *args: str, ok: bool = True) -> subprocess.CompletedProcess:
        """An installed command (``microbot-...``) or the venv's python, from the work directory."""
        exe = str(self.venv / "bin" / args[0])
        proc = subprocess.run([exe, *args[1:]], cwd=self.work, env=self.env, capture_output=True, text=True, timeout=600)
        assert (proc.returncode == 0) == ok, f"{args}: {proc.returncode}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
        return proc


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Installed:
    return Installed(tmp_path_factory.mktemp("installed"))


def assert_clear_error(proc: subprocess.CompletedProcess, *words: str) -> None:
    """Refused before any work with a message naming ``words``, and no traceback."""
    assert proc.returncode != 0
    assert all(w in proc.stderr for w in words), proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]


@pytest.mark.slow
def test_the_installed_package_is_the_wheel_with_its_configs(installed: Installed):
    code = "import microbot_rl, microbot_rl.locations as l; print(microbot_rl.__file__); print(l.CONFIG_DIR)"
    package, config_dir = installed.run("python", "-c", code).stdout.split()
    assert Path(package).is_relative_to(installed.venv) and Path(config_dir).is_relative_to(installed.venv)
    assert Path(config_dir) == Path(package).parent / "conf"


@pytest.mark.slow
@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_every_installed_command_starts_from_any_directory(installed: Installed, script: str):
    out = installed.run(script, "--help").stdout
    if script in HYDRA:
        assert "== Configuration groups ==" in out
        figures = ", ".join(sorted(p.stem for p in (ROOT / "conf" / "figure").glob("*.yaml")))
        assert f"figure: {figures}\n" in out  # the groups of the shipped configs
    else:
        assert out.startswith("usage: ")


@pytest.mark.slow
def test_installed_make_scene_and_eval_on_your_own_map(installed: Installed):
    world = [
        "world=straight",
        "world.vessel.radius=12",
        "world.vessel.length=60",
        "world.rbc_fraction=0.05",
        "world.seed=4100",
    ]
    installed.run("microbot-make-scene", *world)
    (saved,) = (installed.work / "results" / "scenes").glob("*.npz")  # under the current directory
    scene = Scene.load(saved)
    assert scene.vessel.radius == 12.0 and scene.n_rbc > 0
    out = installed.work / "own.csv"
    run = ["n_episodes=8", "max_steps=60", "distance=[8,15]", "device=cpu", f"out={out}"]
    installed.run("microbot-eval", f"policy_dir={POLICIES / 'vessels_robust'}", f"map={saved}", *run)
    row = pd.read_csv(out).iloc[0]
    assert row.policy == "vessels_robust" and row.world == saved.stem and 0.0 <= row.success_fraction <= 1.0
    # The shipped table needs a checkout's policies: the command says so, names the keys and
    # paths.root, and stops before any work.
    assert_clear_error(installed.run("microbot-eval", ok=False), "policies.freespace", "paths.root")
    assert not (installed.work / "results" / "lowlevel").exists()


@pytest.mark.slow
def test_installed_train_runs_a_smoke_training_into_the_current_directory(installed: Installed):
    tiny = [
        "total_timesteps=120",
        "algo.learning_starts=60",
        "algo.batch_size=16",
        "env.max_episode_steps=20",
        "algo.buffer_size=1000",
        "callbacks.eval.eval_freq=100",
        "callbacks.eval.evaluator.n_episodes=2",
        "callbacks.eval.evaluator.max_steps=5",
        "callbacks.checkpoint.save_freq=100",
    ]
    installed.run("microbot-train", "experiment=smoke", *tiny)
    (summary,) = (installed.work / "outputs" / "train" / "smoke").glob("*/summary.json")
    assert json.loads(summary.read_text())["total_timesteps"] == 120
    warm = installed.run("microbot-train", "experiment=vessels_robust", ok=False)
    assert_clear_error(warm, "init_from", "paths.root")


@pytest.mark.slow
def test_installed_reproduce_computes_a_case_with_a_checkout_policy(installed: Installed):
    freespace = POLICIES / "freespace"
    installed.run(
        "microbot-reproduce", "figure=fig2", "case=maps", "stage=compute", f"policy_dir={freespace}", "++params.map_points=5"
    )
    cases = installed.work / "results" / "fig2" / "cases"
    assert (cases / "maps.done").is_file()
    assert Path(json.loads((cases / "maps.json").read_text())["policy"]["path"]).resolve() == freespace.resolve()
    missing = installed.run("microbot-reproduce", "figure=fig3", "case=R50_f10", "stage=compute", ok=False)
    assert_clear_error(missing, "policy_dir", "paths.root")
    assert not (installed.work / "results" / "fig3").exists()


@pytest.mark.slow
def test_installed_benchmarks_run_a_small_case_and_say_where_the_checkout_is(installed: Installed):
    bench = installed.work / "bench"
    installed.run("microbot-bench", "--seconds", "0.01", "--out", str(bench / "simulator.csv"))
    simulator = pd.read_csv(bench / "simulator.csv")
    assert {"physics", "physics+sensor"} <= set(simulator.component) and (simulator.per_second > 0).all()
    installed.run(
        "microbot-bench-training", "--quality-only", "--policies", str(POLICIES), "--out", str(bench / "training.csv")
    )
    quality = pd.read_csv(bench / "time_to_quality.csv")
    assert "vessels_robust" in set(quality.policy) and (bench / "time_to_quality.png").is_file()
    assert_clear_error(installed.run("microbot-bench-training", "--quality-only", ok=False), "--policies", "checkout")
    installed.run("microbot-bench-figures", "help", "--directory", str(ROOT), "--out", str(bench / "figures.csv"))
    assert list(pd.read_csv(bench / "figures.csv").target) == ["help", "total"]
    assert_clear_error(installed.run("microbot-bench-figures", "help", ok=False), "--directory", "checkout")
