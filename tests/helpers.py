"""Helpers shared by the test modules: composing conf/ outside a Hydra run, the smoke run."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, open_dict

ROOT = Path(__file__).resolve().parents[1]
CONF = str(ROOT / "conf")


def compose_cfg(config_name: str, tmp_path: Path, overrides: Sequence[str] = ()) -> DictConfig:
    """``config_name`` composed with ``overrides``; paths pinned under ``tmp_path`` and every
    ``hydra:`` interpolation resolved, so the config stands alone without a Hydra run."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose(config_name, overrides=list(overrides), return_hydra_config=True)
    HydraConfig.instance().set_config(cfg)  # for ${hydra:runtime.choices.*}
    with open_dict(cfg):
        cfg.paths.root = str(ROOT)
        cfg.paths.output_dir = str(tmp_path)
        cfg.paths.scene_dir = str(tmp_path / "scenes")
        if "name" in cfg:
            cfg.name = str(cfg.name)
        del cfg.hydra
    return cfg


def smoke_cfg(tmp_path: Path, *overrides: str) -> DictConfig:
    """The ``train`` config of ``experiment=smoke`` (a few hundred steps end to end)."""
    return compose_cfg("train", tmp_path, ["experiment=smoke", *overrides])


class SmokeTraining(NamedTuple):
    """The session's one smoke training: its run directory, its shipped copy, its summary."""

    run: Path
    ship: Path
    summary: dict


def her_buffer(env, size: int, steps: int, seed: int = 0):
    """An ``NStepHerReplayBuffer`` (4 relabelled goals per transition) filled with ``steps``
    random-action steps of the vec env ``env``, each stored with its real next observation."""
    import numpy as np

    from microbot_rl.nav.replay import NStepHerReplayBuffer

    buf = NStepHerReplayBuffer(size, env.observation_space, env.action_space, env=env, device="cpu", n_sampled_goal=4)
    obs = env.reset()
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        action = rng.uniform(-1, 1, size=(1, 2)).astype(np.float32)
        next_obs, reward, done, info = env.step(action)
        real_next = {k: v.copy() for k, v in next_obs.items()}
        if done[0]:
            real_next = {k: info[0]["terminal_observation"][k][None] for k in real_next}
        buf.add(obs, real_next, action, reward, done, info)
        obs = next_obs
    return buf
