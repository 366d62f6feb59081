"""Defaults that don't trap: numba's thread pool in the command line entry points, and the
physics of the registered Gymnasium ids (the one the shipped policies are evaluated in)."""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf
from scipy.stats import binom

import microbot_rl
from microbot_rl.evaluation.lowlevel import SHIPPED_TABLE
from microbot_rl.nav.policy import load_policy
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.spec import WorldSpec
from tests.helpers import ROOT

SCRIPTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]


def _python(code: str, **env: str) -> str:
    """Run ``code`` in a fresh interpreter from the checkout, without ``NUMBA_NUM_THREADS``
    unless given; its last line of output."""
    clean = {k: v for k, v in os.environ.items() if k != "NUMBA_NUM_THREADS"}
    clean["PYTHONPATH"] = str(ROOT)
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env={**clean, **env}, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout.strip().splitlines()[-1]


# --- numba's threads ------------------------------------------------------------------------


def test_every_script_is_a_cli_module_and_the_cli_package_sets_threads_before_numba_loads():
    """Every ``[project.scripts]`` entry lives under :mod:`microbot_rl.cli`, so Python imports
    that package (which sets the threads) before the entry's own imports; importing the package
    ``microbot_rl`` first loads no numba."""
    assert {target.split(":")[0].rsplit(".", 1)[0] for target in SCRIPTS.values()} == {"microbot_rl.cli"}
    out = _python(
        "import os, sys; import microbot_rl; loaded = 'numba' in sys.modules; import microbot_rl.cli;"
        "print(loaded, 'numba' in sys.modules, os.environ['NUMBA_NUM_THREADS'])"
    )
    assert out == "False False 1"


@pytest.mark.parametrize(("given", "expected"), [(None, 1), ("2", 2)], ids=["default", "environment"])
def test_an_entry_point_runs_numba_on_one_thread_unless_the_environment_says(given: str | None, expected: int):
    """The entry point's import path, then a parallel kernel: the pool numba launches has one
    thread, or ``NUMBA_NUM_THREADS`` when the user sets it."""
    module = SCRIPTS["microbot-make-scene"].split(":")[0]
    code = (
        f"import {module}, numba, numpy as np; from microbot_rl.world.voxel_sensor import VoxelSensor;"
        "from microbot_rl.world.scene import Scene; from microbot_rl.world.vessel import FreeSpace;"
        "s = Scene(FreeSpace()); VoxelSensor().sense(s.arrays, np.zeros((4, 3)), np.tile([1.0, 0, 0], (4, 1)));"
        "print(numba.config.NUMBA_NUM_THREADS, numba.get_num_threads())"
    )
    out = _python(code, **({} if given is None else {"NUMBA_NUM_THREADS": given}))
    assert out == f"{expected} {expected}"


def test_importing_the_library_leaves_numba_its_own_default():
    """Only the commands choose one thread; ``import microbot_rl`` in a user's program does not."""
    out = _python(
        "import microbot_rl.world.scene, numba as n; print(n.config.NUMBA_NUM_THREADS == n.config.NUMBA_DEFAULT_NUM_THREADS)"
    )
    assert out == "True"


# --- the registered env ids -----------------------------------------------------------------


def _orientation_drift(env: gym.Env, steps: int = 5) -> float:
    """Largest change of the robot's orientation over ``steps`` control steps with no turning
    (u = 0): zero without rotational noise (dp/dt = 0), of order sqrt(2 D_r t) with it."""
    env.reset(seed=7)
    p0 = env.unwrapped._sim.ori[0].copy()
    for _ in range(steps):
        env.step(np.zeros(2, np.float32))
    return float(np.abs(env.unwrapped._sim.ori[0] - p0).max())


@pytest.mark.parametrize("env_id", microbot_rl.ENV_IDS)
def test_registered_ids_default_to_brownian_noise_and_the_noise_free_world_is_one_keyword_away(env_id: str):
    noise_free = RobotParams(noise=False)
    cases = [
        ({}, True),
        ({"noise": False}, False),
        ({"physics": noise_free}, False),
        ({"physics": noise_free, "noise": True}, True),
    ]
    for kwargs, noise in cases:
        env = gym.make(env_id, **kwargs)
        assert env.unwrapped.physics.noise is noise, kwargs
        drift = _orientation_drift(env)
        t = 5 * env.unwrapped.physics.t_c
        if noise:
            assert drift > 0.1 * np.sqrt(2 * env.unwrapped.physics.d_r * t), kwargs  # rotational diffusion
        else:
            assert drift < 1e-12, kwargs  # no torque, no noise: p is constant


def _table_world(spec: WorldSpec) -> str:
    """The low-level table's world for a map of the training mixture: its own vessel at 10 %
    RBCs (a floor for the 5 % map), or free space for the vessel without RBCs."""
    return "free" if spec.rbc_fraction == 0 else f"R{spec.vessel.radius:.0f}_f10"


def test_the_shipped_figure_policy_succeeds_in_the_registered_default_env_as_in_its_table():
    """The policy of Figs. 3-5 (``conf/reproduce.yaml``'s ``policy_dir``) in
    ``gymnasium.make("microbot_rl/VesselNav-v0", history=policy.history)`` as registered (the
    authors' mixture, 100 steps, arrival within 3 a, noise on), 80 episodes (reset seeds
    1000-1079): its arrivals are no fewer than ``results/lowlevel/metrics.csv`` predicts for the
    mixture's maps (binomial, one-sided at 0.1 %)."""
    policy_dir = OmegaConf.load(ROOT / "conf" / "reproduce.yaml")._get_node("policy_dir")._value()
    figure_policy = Path(policy_dir.replace("${paths.root}", str(ROOT)))
    table = pd.read_csv(ROOT / SHIPPED_TABLE).query(f"policy == '{figure_policy.name}'").set_index("world")
    policy = load_policy(figure_policy, device="cpu")
    seeds = range(1000, 1080)
    envs = [gym.make("microbot_rl/VesselNav-v0", history=policy.history) for _ in seeds]
    env = envs[0].unwrapped
    assert env.physics == RobotParams()  # the evaluated physics: noise on
    expected = sum(w * table.success_fraction[_table_world(s.spec)] for w, s in zip(env.weights, env.scenes, strict=True))
    obs = [e.reset(seed=s)[0] for e, s in zip(envs, seeds, strict=True)]
    arrived = np.zeros(len(envs), bool)
    for step in range(100):
        actions, _ = policy.predict({k: np.stack([o[k] for o in obs]) for k in obs[0]}, deterministic=True)
        steps = [e.step(a) for e, a in zip(envs, actions, strict=True)]
        obs = [s[0] for s in steps]
        arrived |= [s[4]["is_success"] for s in steps]
        assert all(s[3] for s in steps) == (step == 99)  # the registered TimeLimit ends them together
    lowest = binom.ppf(0.001, len(envs), expected)
    assert arrived.sum() >= lowest, (
        f"{arrived.sum()} of {len(envs)} arrived; the table ({expected:.3f}) allows >= {lowest:.0f}"
    )
