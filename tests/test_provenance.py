"""Provenance: the command a result can be rebuilt from, and the library versions."""

import copy
import sys

import torch
from hydra import compose, initialize_config_dir
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import read_write

from microbot_rl.provenance import REPO_ROOT, command_line, library_versions


def test_a_sweep_job_records_the_command_of_that_job_not_the_worker_s(monkeypatch):
    monkeypatch.setattr(sys, "orig_argv", ["python", "-m", "joblib.externals.loky.popen"])
    with initialize_config_dir(str(REPO_ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["experiment=smoke", "seed=1"], return_hydra_config=True)
    for mode, expected in [
        (RunMode.MULTIRUN, "python -m microbot_rl.cli.train experiment=smoke seed=1"),
        (RunMode.RUN, "python -m joblib.externals.loky.popen"),  # a single run: its own argv
    ]:
        job = copy.deepcopy(cfg)
        with read_write(job):
            job.hydra.mode, job.hydra.job.name = mode, "train"
            job.hydra.overrides.task = ["experiment=smoke", "seed=1"]
        HydraConfig.instance().set_config(job)
        try:
            assert command_line() == expected
        finally:
            HydraConfig.instance().cfg = None


def test_the_torch_version_names_its_build():
    assert library_versions()["torch"] == torch.__version__
