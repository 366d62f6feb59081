"""A shared policy is data, not code: every public entry point that loads a policy directory
reads ``policy.safetensors`` and ``config.yaml`` as data, never opens a pickle (``policy.pt``,
``model.zip``) and never instantiates a ``_target_`` of the directory's config; the error
names the file. The safe format acts as the pickled one did, byte for byte."""

from __future__ import annotations

import base64
import json
import os
import pickle
import shutil
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from omegaconf import OmegaConf, open_dict
from stable_baselines3 import DDPG
from stable_baselines3.common.vec_env import DummyVecEnv

from microbot_rl.errors import CheckpointError
from microbot_rl.nav.algorithms import policy_class
from microbot_rl.nav.export import export_model_zip
from microbot_rl.nav.observation import build_observation
from microbot_rl.nav.policy import WEIGHTS, load_policy, save_weights
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.scene import Scene
from tests.helpers import ROOT, compose_cfg, smoke_cfg

SHIPPED = ROOT / "results" / "policies" / "freespace"


class Payload:
    """Unpickled, it runs ``touch <marker>`` (what a stranger's file could do instead)."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


def pickle_payload(marker: Path) -> bytes:
    return pickle.dumps(Payload(marker))


def model_zip_payload(path: Path, marker: Path) -> Path:
    """An SB3 model file whose ``data`` holds a cloudpickled item (SB3 serialises objects so)."""
    item = {":type:": "<class 'function'>", ":serialized:": base64.b64encode(pickle_payload(marker)).decode()}
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("data", json.dumps({"policy_class": item, "observation_space": item}))
        z.writestr("_stable_baselines3_version", "2.9.2")
    return path


def observations(scene: Scene, n: int = 64, seed: int = 7) -> dict[str, np.ndarray]:
    """``n`` observations in ``scene`` (targets 5-25 a away), voxels sensed as the policy does."""
    from microbot_rl.evaluation.lowlevel import sample_starts_targets
    from microbot_rl.world.voxel_sensor import VoxelSensor

    rng = np.random.default_rng(seed)
    pos, targets = sample_starts_targets(scene, n, (5.0, 25.0), rng)
    ori = random_axes(rng, n)
    return build_observation(pos, ori, VoxelSensor(11, 2.5).sense(scene.arrays, pos, ori), targets)


# --- the safe format acts as the pickled one ------------------------------------------------


@pytest.mark.parametrize(
    "overrides",
    [["algo=ddpg_her"], ["algo=td3_her"], ["algo=sac_her"], ["policy=paper"], ["policy.share_features_extractor=true"]],
    ids=["ddpg", "td3", "sac", "paper_net", "shared_trunk"],
)
def test_safetensors_weights_act_as_the_pickled_policy_byte_for_byte(overrides: list[str], tmp_path, r25_scene):
    """A fresh agent's policy saved both ways (SB3's ``policy.pt`` pickle, made by this test,
    and ``policy.safetensors``): the network rebuilt from ``config.yaml`` alone has SB3's
    constructor parameters and tensors, and gives the same action bytes."""
    from microbot_rl.nav.agent import build_model
    from microbot_rl.nav.registration import freespace_env

    cfg = smoke_cfg(tmp_path, *overrides)
    model = build_model(OmegaConf.merge(cfg, {"device": "cpu"}), DummyVecEnv([lambda: freespace_env()]))
    name = cfg.algo.name
    policy_dir = tmp_path / "policy"
    policy_dir.mkdir()
    (policy_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    model.policy.save(policy_dir / "policy.pt")  # the old format
    save_weights(model.policy, policy_dir / WEIGHTS, name)
    old = policy_class(name).load(policy_dir / "policy.pt", device="cpu")
    new = load_policy(policy_dir, device="cpu")
    params = {k: repr(v) for k, v in old._get_constructor_parameters().items() if k != "lr_schedule"}
    assert params == {k: repr(v) for k, v in new.model._get_constructor_parameters().items() if k != "lr_schedule"}
    a, b = old.state_dict(), new.model.state_dict()
    assert a.keys() == b.keys() and all(bool((a[k] == b[k]).all()) for k in a)
    obs = observations(r25_scene)
    assert obs["voxels"].any()  # RBCs in view
    actions = old.predict(obs, deterministic=True)[0]
    assert len(np.unique(actions.round(5), axis=0)) > 32
    assert new.predict(obs, deterministic=True)[0].tobytes() == actions.tobytes()
    assert not new.model.training  # batch norm in eval mode, as SB3's load leaves it for predict


# --- payloads: never run, and the error names the file --------------------------------------


def _entry_points(tmp_path: Path) -> dict[str, Callable[[Path], object]]:
    """Every public way a policy directory is loaded, each as ``load(policy_dir)`` (configs
    composed and the agent built once)."""
    from microbot_rl.cli.eval_lowlevel import main as eval_main
    from microbot_rl.cli.export_model import main as export_main
    from microbot_rl.experiments.cases import policy_for
    from microbot_rl.experiments.runner import run as reproduce
    from microbot_rl.nav.agent import build_model, init_weights
    from microbot_rl.nav.registration import freespace_env

    own_map = ["world=free", "n_episodes=2", "max_steps=3", "device=cpu"]
    eval_cfg = compose_cfg("eval_lowlevel", tmp_path, ["policy_dir=none", *own_map])
    fig4 = compose_cfg("reproduce", tmp_path, ["figure=fig4", "stage=compute", "case=f0_learned", "policy_dir=none"])
    agent = build_model(smoke_cfg(tmp_path, "device=cpu"), DummyVecEnv([lambda: freespace_env()]))

    def evaluate(policy_dir: Path) -> None:  # microbot-eval policy_dir=... on your own map
        with open_dict(eval_cfg):
            eval_cfg.policy_dir = str(policy_dir)
        eval_main(eval_cfg)

    def reproduce_case(policy_dir: Path) -> None:  # microbot-reproduce policy_dir=... (a learned case)
        out = tmp_path / "fig4" / policy_dir.name
        with open_dict(fig4):
            fig4.policy_dir, fig4.out_dir = str(policy_dir), str(out)
        try:
            reproduce(fig4)
        except SystemExit:  # the runner exits non-zero and records the reason
            raise CheckpointError((out / "cases" / "f0_learned.failed").read_text()) from None

    return {
        "load_policy": load_policy,
        "learned_controller": lambda d: policy_for("learned", str(d)),
        "eval_lowlevel": evaluate,
        "reproduce": reproduce_case,
        "export_model_zip": lambda d: export_model_zip(d, tmp_path / "exported.zip"),
        "export_model_cli": lambda d: export_main([str(d), "--out", str(tmp_path / "exported_cli.zip")]),
        "init_from_dir": lambda d: init_weights(agent, d, "ddpg"),  # microbot-train init_from=...
        "init_from_file": lambda d: init_weights(agent, d / WEIGHTS, "ddpg"),
    }


ENTRY_POINTS = [
    "load_policy",
    "learned_controller",
    "eval_lowlevel",
    "reproduce",
    "export_model_zip",
    "export_model_cli",
    "init_from_dir",
    "init_from_file",
]


def payload_dirs(root: Path, marker: Path) -> dict[str, tuple[Path, str]]:
    """Policy directories a stranger could send, and the file each error must name."""
    shipped_cfg = yaml.safe_load((SHIPPED / "config.yaml").read_text())
    dirs: dict[str, tuple[Path, str]] = {}

    def make(name: str) -> Path:
        d = root / name
        d.mkdir(parents=True)
        return d

    d = make("pickles_only")  # the old format: policy.pt and model.zip, a fine config
    (d / "policy.pt").write_bytes(pickle_payload(marker))
    model_zip_payload(d / "model.zip", marker)
    shutil.copy(SHIPPED / "config.yaml", d / "config.yaml")
    dirs["pickles_only"] = d, "policy.safetensors"
    d = make("pickle_as_safetensors")  # a pickle under the safe name
    (d / WEIGHTS).write_bytes(pickle_payload(marker))
    shutil.copy(SHIPPED / "config.yaml", d / "config.yaml")
    dirs["pickle_as_safetensors"] = d, WEIGHTS
    # a _target_ where the loader reads values: os.system (which Hydra 1.3.8 itself blocks)
    # and numpy.save (which it calls: test_the_payloads_are_live)
    targets = {"physics": ("os.system", [f"touch {marker}"]), "sensor": ("numpy.save", [str(marker), [1]])}
    for key, (target, args) in targets.items():
        d = make(f"target_in_{key}")
        shutil.copy(SHIPPED / WEIGHTS, d / WEIGHTS)
        cfg = json.loads(json.dumps(shipped_cfg))
        cfg[key] = {"_target_": target, "_args_": args}
        (d / "config.yaml").write_text(yaml.safe_dump(cfg))
        dirs[f"target_in_{key}"] = d, "config.yaml"
    d = make("target_in_noise")  # the node model.zip's agent is built from
    shutil.copy(SHIPPED / WEIGHTS, d / WEIGHTS)
    cfg = json.loads(json.dumps(shipped_cfg))
    cfg["algo"]["noise"] = {"_target_": "os.system", "_args_": [f"touch {marker}"]}
    (d / "config.yaml").write_text(yaml.safe_dump(cfg))
    dirs["target_in_noise"] = d, "config.yaml"
    d = make("yaml_python_tag")  # PyYAML's unsafe loader would call os.system
    shutil.copy(SHIPPED / WEIGHTS, d / WEIGHTS)
    tagged = (SHIPPED / "config.yaml").read_text() + f"\nextra: !!python/object/apply:os.system ['touch {marker}']\n"
    (d / "config.yaml").write_text(tagged)
    dirs["yaml_python_tag"] = d, "config.yaml"
    return dirs


def test_the_payloads_are_live(tmp_path):
    """What the entry points must never do: plain unpickling, SB3's own ``load`` of the
    ``model.zip`` and Hydra's ``instantiate`` of the config each run the command."""
    from hydra.utils import instantiate

    marker = tmp_path / "ran.npy"  # numpy.save's name for it
    pickle.loads(pickle_payload(marker))
    assert marker.is_file()
    marker.unlink()
    with pytest.raises(Exception):  # noqa: B017 (it fails once the payload ran)
        DDPG.load(model_zip_payload(tmp_path / "model.zip", marker), device="cpu")
    assert marker.is_file()
    marker.unlink()
    dirs = payload_dirs(tmp_path / "dirs", marker)
    instantiate(OmegaConf.create(yaml.safe_load((dirs["target_in_sensor"][0] / "config.yaml").read_text())).sensor)
    assert marker.is_file()
    marker.unlink()
    with pytest.raises(Exception):  # noqa: B017 (PyYAML's unsafe loader runs the tag, then the dict is odd)
        yaml.unsafe_load((dirs["yaml_python_tag"][0] / "config.yaml").read_text())
        raise RuntimeError("ran")
    assert marker.is_file()


def test_no_entry_point_runs_a_payload_and_each_error_names_the_file(tmp_path):
    marker = tmp_path / "ran.npy"
    dirs = payload_dirs(tmp_path / "dirs", marker)
    loads = _entry_points(tmp_path)
    assert sorted(loads) == sorted(ENTRY_POINTS)
    for case, (policy_dir, file) in dirs.items():
        for name, load in loads.items():
            if file == "config.yaml" and name.startswith("init_from"):  # a warm start takes the tensors alone
                load(policy_dir)  # it never reads the payload's node: loaded, nothing ran
            else:
                with pytest.raises(CheckpointError) as error:
                    load(policy_dir)
                assert str(policy_dir / file) in str(error.value), (case, name, str(error.value))
            assert not marker.exists(), (case, name)
    with pytest.raises(CheckpointError, match=r"policy\.pt and model\.zip beside them: pickled, never opened"):
        load_policy(dirs["pickles_only"][0])
    with pytest.raises(CheckpointError, match=r"physics\._target_ = 'os\.system' is refused"):
        load_policy(dirs["target_in_physics"][0])


def test_a_pickle_named_as_the_weights_path_is_refused_before_it_is_opened(tmp_path):
    marker = tmp_path / "ran"
    pt = tmp_path / "policy.pt"
    pt.write_bytes(pickle_payload(marker))
    shutil.copy(SHIPPED / "config.yaml", tmp_path / "config.yaml")
    with pytest.raises(CheckpointError, match=rf"^policy file {pt}: only policy\.safetensors is loaded"):
        load_policy(pt)
    from microbot_rl.nav.agent import build_model, init_weights
    from microbot_rl.nav.registration import freespace_env

    agent = build_model(smoke_cfg(tmp_path, "device=cpu"), DummyVecEnv([lambda: freespace_env()]))
    with pytest.raises(CheckpointError, match=rf"^init_from = {pt}: only policy\.safetensors"):
        init_weights(agent, pt, "ddpg")
    assert not marker.exists()


def test_corrupt_missing_or_mismatched_weights_are_errors_naming_the_file(tmp_path):
    good = (SHIPPED / WEIGHTS).read_bytes()
    cases = {
        "truncated": good[: len(good) // 2],
        "empty": b"",
        "garbage": b"\x00" * 64,
    }
    for name, data in cases.items():
        d = tmp_path / name
        d.mkdir()
        (d / WEIGHTS).write_bytes(data)
        shutil.copy(SHIPPED / "config.yaml", d / "config.yaml")
        with pytest.raises(CheckpointError, match=rf"^policy weights {d / WEIGHTS} are corrupt"):
            load_policy(d)
    missing = tmp_path / "missing"
    missing.mkdir()
    shutil.copy(SHIPPED / "config.yaml", missing / "config.yaml")
    with pytest.raises(CheckpointError, match=rf"^policy weights {missing / WEIGHTS} do not exist"):
        load_policy(missing)
    no_config = tmp_path / "no_config"
    no_config.mkdir()
    shutil.copy(SHIPPED / WEIGHTS, no_config / WEIGHTS)
    with pytest.raises(CheckpointError, match=rf"^policy config {no_config / 'config.yaml'} does not exist"):
        load_policy(no_config)
    # TD3 weights under a DDPG config (one critic, not two): named, not loaded half-way
    other = tmp_path / "other_algo"
    other.mkdir()
    shutil.copy(ROOT / "results" / "policies" / "vessels_robust_td3" / WEIGHTS, other / WEIGHTS)
    shutil.copy(SHIPPED / "config.yaml", other / "config.yaml")
    with pytest.raises(CheckpointError, match=rf"^policy weights {other / WEIGHTS} are 'td3' weights"):
        load_policy(other)


# --- the ablation runs ship without weights ------------------------------------------------


def test_an_ablation_run_without_weights_says_how_to_train_it(tmp_path):
    from microbot_rl.nav.agent import build_model, init_weights
    from microbot_rl.nav.registration import freespace_env

    run = ROOT / "results" / "ablation" / "vessels_robust_chain"
    assert (run / "config.yaml").is_file() and not (run / WEIGHTS).exists()
    train = "microbot-train experiment=ablation/vessels_robust_chain ship=true ship_dir=results/ablation/vessels_robust_chain"
    with pytest.raises(CheckpointError, match=rf"^policy weights {run / WEIGHTS} do not exist; .*{train}$"):
        load_policy(run)
    # a chain link warm-started from another ablation run: its parent must be trained first
    cfg = compose_cfg("train", tmp_path, ["experiment=ablation/vessels_robust_heldreplay2"])
    model = build_model(smoke_cfg(tmp_path, "device=cpu"), DummyVecEnv([lambda: freespace_env()]))
    with pytest.raises(CheckpointError, match=r"experiment=ablation/vessels_robust_heldreplay ship=true"):
        init_weights(model, Path(cfg.init_from), "ddpg")


def _table_cfg(tmp_path: Path, out: Path, policies: dict[str, Path]):
    cfg = compose_cfg(
        "eval_lowlevel", tmp_path, [f"out={out}", "n_episodes=4", "max_steps=20", "map_seeds=[4001]", "n_jobs=1"]
    )
    with open_dict(cfg):
        cfg.policies = {k: str(v) for k, v in policies.items()}
        cfg.wrapped = None
        free = next(c for c in cfg.cases if c.policy == "freespace")
        chain = next(c for c in cfg.cases if c.policy == "vessels_robust_chain" and c.world_name == "R50_f10")
        cfg.cases = [chain, free]
        cfg.device = "cpu"
    return cfg


def test_eval_lowlevel_keeps_the_committed_rows_of_a_policy_without_weights(tmp_path, capsys):
    """``make eval-lowlevel`` / ``make validate``: an ablation row is copied from the committed
    table and said so; the other rows run; without a committed row it stops before running."""
    from microbot_rl.cli.eval_lowlevel import main as eval_main

    committed = pd.read_csv(ROOT / "results" / "lowlevel" / "metrics.csv")
    out = tmp_path / "table.csv"
    shutil.copy(ROOT / "results" / "lowlevel" / "metrics.csv", out)
    chain = ROOT / "results" / "ablation" / "vessels_robust_chain"
    eval_main(_table_cfg(tmp_path, out, {"freespace": SHIPPED, "vessels_robust_chain": chain}))
    said = capsys.readouterr().out
    assert f"vessels_robust_chain: committed rows kept (R50_f10) from {out}: policy weights {chain / WEIGHTS}" in said
    assert "microbot-train experiment=ablation/vessels_robust_chain" in said
    table = pd.read_csv(out)
    assert table[["policy", "world"]].values.tolist() == [["vessels_robust_chain", "R50_f10"], ["freespace", "free"]]
    row = committed[(committed.policy == "vessels_robust_chain") & (committed.world == "R50_f10")]
    pd.testing.assert_frame_equal(table.iloc[[0]].reset_index(drop=True), row.reset_index(drop=True))
    free = table.iloc[1]
    assert free.n_episodes_per_map == 4 and 0.0 <= free.success_fraction <= 1.0  # run now, not the committed 200
    empty = tmp_path / "empty.csv"
    pd.DataFrame(columns=committed.columns).to_csv(empty, index=False)
    with pytest.raises(CheckpointError, match=r"^vessels_robust_chain cannot run: policy weights .* no row for it on R50_f10"):
        eval_main(_table_cfg(tmp_path, empty, {"freespace": SHIPPED, "vessels_robust_chain": chain}))
    assert pd.read_csv(empty).empty  # refused before anything ran or was written


@pytest.mark.slow
def test_make_held_keeps_the_committed_row_of_a_case_without_weights(tmp_path, capsys):
    from microbot_rl.experiments.runner import run as reproduce

    out = tmp_path / "held"
    shutil.copytree(ROOT / "results" / "held", out, ignore=shutil.ignore_patterns("cases", "*.png"))
    cfg = compose_cfg("reproduce", tmp_path, ["figure=held", "stage=all", f"out_dir={out}"])
    with open_dict(cfg):
        cfg.cases = {k: cfg.cases[k] for k in ("R50_f10_chain", "R50_f10_sac_chain")}
    reproduce(cfg)
    said = capsys.readouterr().out
    assert "held case R50_f10_chain: policy weights" in said and "committed row kept" in said
    committed = pd.read_csv(ROOT / "results" / "held" / "metrics.csv")
    want = committed[committed.case.isin(["R50_f10_chain", "R50_f10_sac_chain"])].reset_index(drop=True)
    pd.testing.assert_frame_equal(pd.read_csv(out / "metrics.csv"), want)
    states = pd.read_csv(out / "plot_data" / "first_map_states.csv")
    assert set(states.case) == {"R50_f10_chain", "R50_f10_sac_chain"} and (out / "held.png").is_file()
    (out / "metrics.csv").unlink()
    with pytest.raises(CheckpointError, match=r"^held case R50_f10_chain: policy weights .* no committed row"):
        reproduce(cfg)
