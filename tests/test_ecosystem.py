"""The ecosystem a user of SB3, the RL Zoo, Gymnasium and Hydra brings: SB3 model files, the
zoo's hyperparameters, ``gymnasium.make`` kwargs, ``device=auto``, an evaluation on your own
map and the interactive 3-D view of a figure case."""

from __future__ import annotations

import inspect
import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
import torch
from omegaconf import OmegaConf, open_dict
from stable_baselines3 import DDPG, SAC, TD3

import microbot_rl
from microbot_rl.errors import ConfigError
from microbot_rl.evaluation.lowlevel import SHIPPED_TABLE, own_map_out, own_map_table
from microbot_rl.nav import registration
from microbot_rl.nav.observation import build_observation
from microbot_rl.nav.policy import WEIGHTS, load_policy
from microbot_rl.nav.replay import NStepHerReplayBuffer
from microbot_rl.nav.training import SHIPPED_FILES
from microbot_rl.world.maps import make_scene
from microbot_rl.world.rbc import random_axes, rbc_volume
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import FreeSpace, StraightVessel
from tests.helpers import ROOT, SmokeTraining, compose_cfg, smoke_cfg

POLICIES = sorted(p for p in (ROOT / "results" / "policies").glob("*") if p.is_dir())
LOADERS = {"ddpg": DDPG, "td3": TD3, "sac": SAC}
CHROMIUM = Path("/usr/bin/chromium")


def observations(sensor, n: int = 16, seed: int = 3000, policy=None) -> dict[str, np.ndarray]:
    """``n`` observations in free space, starts and targets spread over 5-40 a; for a
    ``policy`` with motion memory, a few random last steps in its history."""
    from microbot_rl.evaluation.lowlevel import sample_starts_targets
    from microbot_rl.nav.observation import MotionHistory

    rng = np.random.default_rng(seed)
    scene = Scene(FreeSpace())
    pos, targets = sample_starts_targets(scene, n, (5.0, 40.0), rng)
    ori = random_axes(rng, n)
    history = None
    if policy is not None and policy.history:
        history = MotionHistory(policy.history, policy.physics.step_length)
        history.reset(pos)
        for _ in range(policy.history):
            history.record(pos + rng.normal(scale=0.5, size=pos.shape), rng.uniform(-1, 1, (n, 2)))
    return build_observation(pos, ori, sensor.sense(scene.arrays, pos, ori), targets, history)


def algo_of(policy_dir: Path) -> str:
    return OmegaConf.load(policy_dir / "config.yaml").algo.get("name", "ddpg")


# --- SB3 model files -----------------------------------------------------------------------------


def test_learn_ship_export_model_zip_acts_as_the_policy(smoke_training: SmokeTraining, tmp_path):
    """learn -> ship (policy.safetensors) -> export model.zip on request -> DDPG.load -> the
    same actions as the shipped weights."""
    ship = smoke_training.ship
    assert "model.zip" not in SHIPPED_FILES and not (ship / "model.zip").exists()  # a pickle: on request only
    zipped = export_model(ship, tmp_path)
    model = DDPG.load(zipped, device="cpu")  # no env needed
    policy = load_policy(ship, device="cpu")
    obs = observations(policy.sensor)
    actions, _ = model.predict(obs, deterministic=True)
    assert len(np.unique(actions.round(6), axis=0)) > 1  # it depends on the target
    np.testing.assert_array_equal(actions, policy.predict(obs, deterministic=True)[0])
    assert model.num_timesteps == smoke_training.summary["total_timesteps"]
    # Small: the weights and hyperparameters, no replay buffer.
    names = zipfile.ZipFile(zipped).namelist()
    assert "policy.pth" in names and not any("replay" in n for n in names)
    assert zipped.stat().st_size < 1.2 * (ship / WEIGHTS).stat().st_size + 50e3
    # Training continues from it with HER, given an env.
    cfg = smoke_cfg(tmp_path)
    env = registration.freespace_env(sensor=policy.sensor, max_episode_steps=10)
    her = {"replay_buffer_class": NStepHerReplayBuffer, "replay_buffer_kwargs": {**cfg.algo.her, "gamma": cfg.algo.gamma}}
    # learning_starts: HER samples only finished episodes
    more = DDPG.load(zipped, env=env, device="cpu", **her, learning_starts=model.num_timesteps + 15)
    more.learn(40, reset_num_timesteps=False)
    assert more.num_timesteps == model.num_timesteps + 40


def export_model(policy_dir: Path, tmp_path: Path) -> Path:
    """``python -m microbot_rl.cli.export_model <policy_dir> --out ...`` (``make export-policies``)."""
    from microbot_rl.cli.export_model import main as export_main

    out = tmp_path / f"{policy_dir.name}.zip"
    export_main([str(policy_dir), "--out", str(out)])
    return out


@pytest.mark.parametrize("policy_dir", POLICIES, ids=lambda p: p.name)
def test_exported_model_zip_opens_with_its_algorithm_and_acts_as_the_shipped_weights(policy_dir: Path, tmp_path):
    zipped = export_model(policy_dir, tmp_path)
    model = LOADERS[algo_of(policy_dir)].load(zipped, device="cpu")
    policy = load_policy(policy_dir, device="cpu")
    obs = observations(policy.sensor, policy=policy)
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], policy.predict(obs, deterministic=True)[0])
    summary = json.loads((policy_dir / "summary.json").read_text())
    assert model.num_timesteps == summary["total_timesteps"]
    assert zipped.stat().st_size < 3e6


# --- the zoo's hyperparameters ---------------------------------------------------------------


@pytest.mark.parametrize("algo", ["ddpg", "td3", "sac"])
def test_zoo_hyperparams_are_the_training_configs(algo: str, tmp_path):
    from microbot_rl.nav.agent import policy_kwargs
    from microbot_rl.nav.algorithms import algorithm_kwargs
    from microbot_rl.nav.features import VoxelTargetExtractor

    space: dict = {}
    exec((ROOT / "hyperparams" / f"{algo}.py").read_text(), space)  # as the zoo reads it
    hyper = space["hyperparams"]
    assert set(hyper) == set(microbot_rl.ENV_IDS)
    for env_id, env in (("microbot_rl/FreeSpaceNav-v0", "freespace"), ("microbot_rl/VesselNav-v0", "vessels")):
        cfg = compose_cfg("train", tmp_path, [f"algo={algo}_her", f"env={env}"])
        h = hyper[env_id]
        assert h["policy_kwargs"] == policy_kwargs(cfg)
        assert h["policy_kwargs"]["features_extractor_class"] is VoxelTargetExtractor
        algo_cfg = OmegaConf.to_container(cfg.algo, resolve=True)
        assert {k: h[k] for k in algorithm_kwargs(algo_cfg)} == algorithm_kwargs(algo_cfg)
        assert h["replay_buffer_class"] == "HerReplayBuffer"
        # the zoo's HerReplayBuffer: one-step targets, uniform replay (the defaults)
        assert algo_cfg["her"].pop("n_steps") == 1 and algo_cfg["her"].pop("held_share") == 0
        algo_cfg["her"].pop("held_step")
        assert h["replay_buffer_kwargs"] == algo_cfg["her"]
        assert ("action_noise" in h) == (algo != "sac")
        [callback] = h["callback"]
        assert callback == {"microbot_rl.nav.callbacks.CurriculumCallback": OmegaConf.to_container(cfg.curriculum)}


def _run(args: list[str], cwd: Path, timeout: int = 900) -> subprocess.CompletedProcess:
    proc = subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


@pytest.mark.slow
def test_zoo_trains_and_replays_a_shipped_policy(tmp_path):
    """``rl_zoo3.train`` with hyperparams/ddpg.py for 300 steps, and ``rl_zoo3.enjoy`` of the
    shipped vessels_robust exported as model.zip (``pip install -e '.[zoo]'``)."""
    pytest.importorskip("rl_zoo3")
    zoo = [sys.executable, "-m"]
    common = ["--algo", "ddpg", "--env", "microbot_rl/VesselNav-v0", "--gym-packages", "microbot_rl", "--device", "cpu"]
    _run(
        [
            *zoo,
            "rl_zoo3.train",
            *common,
            "--env-kwargs",
            "noise:False",  # the authors' noise-free training world, as microbot-train
            "-conf",
            "hyperparams/ddpg.py",
            "-n",
            "300",
            "--eval-freq",
            "-1",
            "--seed",
            "0",
            "-f",
            str(tmp_path / "logs"),
            "--hyperparams",
            "learning_starts:100",
            "batch_size:32",
            "buffer_size:2000",
        ],
        ROOT,
    )
    run = tmp_path / "logs" / "ddpg" / "microbot_rl-VesselNav-v0_1"
    episodes = pd.read_csv(run / "0.monitor.csv", skiprows=1)
    assert episodes.l.tolist() == [100, 100, 100]  # the registered TimeLimit
    config = (run / "microbot_rl-VesselNav-v0" / "config.yml").read_text()
    assert "!!python/name:microbot_rl.nav.features.VoxelTargetExtractor" in config
    trained = DDPG.load(run / "microbot_rl-VesselNav-v0.zip", device="cpu", env=gym.make("microbot_rl/FreeSpaceNav-v0"))
    assert trained.num_timesteps == 300
    # enjoy reads <folder>/<algo>/<env name>.zip (--exp-id -1): lay the shipped file out so.
    layout = tmp_path / "zoo" / "ddpg"
    layout.mkdir(parents=True)
    export_model(ROOT / "results/policies/vessels_robust", tmp_path)  # make zoo-enjoy's step
    shutil.copy(tmp_path / "vessels_robust.zip", layout / "microbot_rl-VesselNav-v0.zip")
    out = _run(
        [
            *zoo,
            "rl_zoo3.enjoy",
            *common,
            "-f",
            str(tmp_path / "zoo"),
            "--exp-id",
            "-1",
            "--no-render",
            "--deterministic",
            "-n",
            "300",
        ],
        ROOT,
    ).stdout
    assert "3 Episodes" in out and "Mean episode length: 100.00" in out
    success = float(re.search(r"Success rate: ([\d.]+)%", out).group(1))
    assert 0.0 <= success <= 100.0


# --- gymnasium.make kwargs --------------------------------------------------------------------


@pytest.mark.parametrize("steps", [None, 7, 130])
def test_gymnasium_make_max_episode_steps_sets_the_episode_length(steps: int | None):
    kwargs = {} if steps is None else {"max_episode_steps": steps}
    env = gym.make("microbot_rl/FreeSpaceNav-v0", **kwargs)
    env.reset(seed=0)
    for t in range(1, 200):  # noqa: B007 (t counts the steps)
        *_, terminated, truncated, _ = env.step(np.zeros(2, np.float32))
        assert not terminated
        if truncated:
            break
    assert t == (steps or 100)


def test_gymnasium_make_passes_factory_kwargs():
    spec = WorldSpec(StraightVessel(12.0, 60.0), 0.0)
    env = gym.make("microbot_rl/VesselNav-v0", maps=[spec], max_episode_steps=5, task=registration.ReachTarget(3.0, 2.0, 10.0))
    obs, _ = env.reset(seed=1)
    assert env.unwrapped.scenes[0].vessel == spec.vessel
    assert np.abs(obs["desired_goal"] - obs["achieved_goal"]).max() <= 10.0
    truncated = [env.step(np.zeros(2, np.float32))[3] for _ in range(5)]
    assert truncated == [False, False, False, False, True]


@pytest.mark.parametrize("factory", [registration.freespace_env, registration.vessel_env])
def test_every_env_factory_kwarg_is_documented(factory):
    doc = inspect.getdoc(factory)
    missing = [p for p in inspect.signature(factory).parameters if f":param {p}:" not in doc]
    assert not missing, f"{factory.__name__} lacks :param: for {missing}"


# --- device=auto ------------------------------------------------------------------------------


def test_device_auto_is_the_default_and_picks_the_gpu_only_when_present(tmp_path):
    expected = "cuda" if torch.cuda.is_available() else "cpu"
    assert smoke_cfg(tmp_path).device == "auto"
    assert compose_cfg("eval_lowlevel", tmp_path).device == "auto"
    assert load_policy(POLICIES[0]).model.device.type == expected
    assert load_policy(POLICIES[0], device="cpu").model.device.type == "cpu"


def test_a_bad_device_is_a_config_error_naming_the_key(tmp_path):
    from microbot_rl.cli.eval_lowlevel import main as eval_main
    from microbot_rl.nav.training import train

    with pytest.raises(ConfigError, match=r"^device = 'gpu' .*cuda"):
        train(smoke_cfg(tmp_path, "device=gpu"), tmp_path / "run")
    assert not (tmp_path / "run").exists()  # refused before anything was written
    with pytest.raises(ConfigError, match=r"^device = 'gpu'"):
        load_policy(POLICIES[0], device="gpu")
    with pytest.raises(ConfigError, match=r"^device = 'tpu'"):
        eval_main(compose_cfg("eval_lowlevel", tmp_path, ["device=tpu"]))


# --- evaluation on your own map ---------------------------------------------------------------

OWN_WORLD = [
    "world=straight",
    "world.vessel.radius=12",
    "world.vessel.length=60",
    "world.rbc_fraction=0.05",
    "world.seed=4100",
]
OWN_RUN = ["n_episodes=12", "max_steps=60", "distance=[8,15]"]


def test_own_map_out_refuses_the_shipped_table(tmp_path):
    with pytest.raises(ConfigError, match=r"^out = .*results/lowlevel/metrics\.csv"):
        own_map_out(ROOT / SHIPPED_TABLE, ROOT)
    with pytest.raises(ConfigError, match=r"^out = "):
        own_map_out(ROOT / "results" / "lowlevel" / ".." / "lowlevel" / "metrics.csv", ROOT)
    assert own_map_out(tmp_path / "mine.csv", ROOT) == (tmp_path / "mine.csv").resolve()


def test_own_map_from_a_world_config_and_from_its_saved_file_agree(tmp_path):
    """The command on a world config and on the map file ``microbot-make-scene`` saved for
    it: the same map, so the same table (noise seeded)."""
    from microbot_rl.cli.eval_lowlevel import main as eval_main

    shipped = (ROOT / SHIPPED_TABLE).read_bytes()
    policy = "policy_dir=" + str(ROOT / "results/policies/vessels_robust")
    cfg = compose_cfg("eval_lowlevel", tmp_path, [policy, *OWN_WORLD, *OWN_RUN, "device=cpu"])
    eval_main(cfg)
    by_world = pd.read_csv(tmp_path / "lowlevel.csv")
    spec = WorldSpec(StraightVessel(12.0, 60.0), 0.05, 4100)
    saved = make_scene(spec).save(tmp_path / "maps")  # what microbot-make-scene writes
    out = tmp_path / "by_file.csv"
    by_map = [policy, f"map={saved}", f"out={out}", *OWN_RUN, "device=cpu"]
    eval_main(compose_cfg("eval_lowlevel", tmp_path, by_map))
    by_file = pd.read_csv(out)
    cols = ["success_fraction", "mean_steps", "steps_over_optimal", "n_maps"]
    pd.testing.assert_frame_equal(by_world[cols], by_file[cols])
    row = by_world.iloc[0]
    assert row.policy == "vessels_robust" and row.world == "R12_H60_f0.05" and row.n_maps == 1
    assert 0.5 <= row.success_fraction <= 1.0 and row.steps_over_optimal >= 1.0
    assert by_file.world.iloc[0] == saved.stem
    with pytest.raises(ConfigError, match=r"^out = "):
        eval_main(compose_cfg("eval_lowlevel", tmp_path, [policy, *OWN_WORLD, f"out={ROOT / SHIPPED_TABLE}"]))
    assert (ROOT / SHIPPED_TABLE).read_bytes() == shipped


def test_own_map_over_several_seeds_gives_an_interval(tmp_path):
    policy = load_policy(ROOT / "results/policies/vessels_robust", device="cpu")
    spec = WorldSpec(StraightVessel(12.0, 60.0), 0.05, 4100)
    table = own_map_table(policy, "vessels_robust", spec, None, [4100, 4101, 4102], [8, 15], 8, 60, 2.0, 0, str(tmp_path))
    row = table.iloc[0]
    assert row.n_maps == 3
    assert row.success_fraction_ci_low <= row.success_fraction <= row.success_fraction_ci_high
    with pytest.raises(ConfigError, match=r"^map = "):
        own_map_table(policy, "p", spec, tmp_path / "x.npz", None, [8, 15], 8, 60, 2.0, 0)


# --- the 3-D view -----------------------------------------------------------------------------


def test_rbc_surface_encloses_the_rbc_volume_and_lies_on_its_boundary():
    from microbot_rl.experiments.view import rbc_surface

    rng = np.random.default_rng(0)
    centres, axes = rng.uniform(-20, 20, (5, 3)), random_axes(rng, 5)
    scales = rng.uniform(1.5, 2.0, 5)
    verts, tri = rbc_surface(centres, axes, scales, n_angles=48)
    a, b, c = verts[tri[:, 0]], verts[tri[:, 1]], verts[tri[:, 2]]
    volume = np.abs(np.einsum("ij,ij->i", a, np.cross(b, c)).reshape(5, -1).sum(1)) / 6
    np.testing.assert_allclose(volume, rbc_volume(scales), rtol=0.005)  # a 48-gon's area
    owner = np.repeat(np.arange(5), len(verts) // 5)
    d = verts - centres[owner]
    h = np.abs(np.einsum("ij,ij->i", d, axes[owner]))
    rho = np.sqrt(np.maximum((d**2).sum(1) - h**2, 0.0))
    s = scales[owner]
    on_face = np.isclose(h, 0.5 * s + 0.2 * rho, atol=1e-9)
    on_rim = np.isclose(rho, 4 * s, atol=1e-9) & (h <= 1.3 * s + 1e-9)
    assert np.all(on_face | on_rim)


def view_cfg(tmp_path: Path, figure: str, case: str, out_dir: Path | None = None):
    cfg = compose_cfg("view", tmp_path, [f"figure={figure}", f"case={case}"])
    with open_dict(cfg):
        cfg.paths.scene_dir = str(ROOT / "results" / "scenes")  # the map cache (placed if absent)
        if out_dir is not None:
            cfg.out_dir = str(out_dir)
    return cfg


def test_view_rebuilds_the_map_the_trajectories_ran_on(tmp_path):
    """Fig. 4 f5: the saved trajectories avoid the RBCs of the rebuilt map (robot centres never
    enter a padded RBC), but not those of the next seed's map."""
    from microbot_rl.experiments.view import case_view

    view, scene = case_view(view_cfg(tmp_path, "fig4", "f5_learned"))
    assert view.world.rbc_fraction == 0.05 and view.world.vessel == StraightVessel(50.0, 100.0)
    xyz = view.trajectories[["x", "y", "z"]].to_numpy()
    assert len(xyz) > 500 and view.path is not None
    np.testing.assert_allclose(view.targets, view.path[-1:])
    inside = scene.blocked(xyz).mean()
    other = make_scene(view.world.replace(seed=view.world.seed + 1), ROOT / "results" / "scenes")
    assert inside < 0.02 and other.blocked(xyz).mean() > 4 * inside
    # Without the (uncommitted) case records, the figure config gives the same map.
    bare = tmp_path / "fig4"
    shutil.copytree(ROOT / "results" / "fig4" / "plot_data", bare / "plot_data")
    view2, _ = case_view(view_cfg(tmp_path, "fig4", "f5_learned", bare))
    assert view2.source == "figure config" and view2.world == view.world


def test_view_refuses_a_case_without_trajectories(tmp_path):
    from microbot_rl.experiments.view import case_view

    with pytest.raises(ConfigError, match=r"^case = 'nope'"):
        case_view(view_cfg(tmp_path, "fig4", "nope"))
    with pytest.raises(ConfigError, match=r"^case = 'f5_direct'"):  # plot data keeps learned only
        case_view(view_cfg(tmp_path, "fig4", "f5_direct"))


@pytest.mark.slow
def test_view_html_renders_in_headless_chromium(tmp_path):
    """``python -m microbot_rl.view`` writes one HTML file that headless Chromium (Debian's
    ``chromium`` package: ``apt-get install -y chromium``) renders into a WebGL canvas."""
    assert CHROMIUM.is_file(), "needs Debian's chromium: apt-get install -y chromium"
    out = tmp_path / "view.html"
    _run(
        [
            sys.executable,
            "-m",
            "microbot_rl.view",
            "figure=fig3",
            "case=lattice_centre",
            f"out={out}",
            f"hydra.run.dir={tmp_path / 'run'}",
        ],
        ROOT,
        600,
    )
    html = out.read_text()
    assert not re.search(r"<script[^>]*\bsrc=", html) and "Plotly.newPlot" in html  # inlined
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path / 'chromium'}",
        "--window-size=1000,800",
        "--virtual-time-budget=20000",
    ]
    dom = _run([str(CHROMIUM), *flags, "--dump-dom", out.as_uri()], tmp_path, 300).stdout
    assert re.search(r'class="[^"]*gl-container', dom) and "<canvas" in dom
    shot = tmp_path / "shot.png"
    _run([str(CHROMIUM), *flags, f"--screenshot={shot}", out.as_uri()], tmp_path, 300)
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    drawn = (np.abs(pixels - 255.0).sum(axis=2) > 30).mean()  # not white
    assert pixels.std() > 10 and drawn > 0.05
    assert os.path.getsize(out) < 20e6


def test_shipped_table_runs_wrapped_controllers_on_the_policy_they_wrap(tmp_path):
    """``wrapped`` rows: a controller built on a loaded policy (its sensor and physics kept)."""
    from microbot_rl.cli.eval_lowlevel import main as eval_main

    out = tmp_path / "table.csv"
    run = [f"out={out}", "n_episodes=6", "max_steps=40", "map_seeds=[4001]", "n_jobs=1"]
    cfg = compose_cfg("eval_lowlevel", tmp_path, [*run, "device=cpu"])
    with open_dict(cfg):
        cfg.policies = {"vessels_robust": cfg.policies.vessels_robust}
        cfg.wrapped.vessels_robust_critic_search.grid = 3
        r50 = next(c for c in cfg.cases if c.policy == "vessels_robust" and c.world_name == "R50_f10")
        cfg.cases = [OmegaConf.merge(r50, {"policy": name}) for name in ("vessels_robust", "vessels_robust_critic_search")]
    eval_main(cfg)
    table = pd.read_csv(out)
    assert table.policy.tolist() == ["vessels_robust", "vessels_robust_critic_search"]
    assert (table.world == "R50_f10").all() and (table.success_fraction > 0).all()
    with open_dict(cfg):
        cfg.wrapped.vessels_robust_critic_search.policy = "route_oracle"
    with pytest.raises(ConfigError, match=r"^wrapped\.vessels_robust_critic_search\.policy = "):
        eval_main(cfg)
