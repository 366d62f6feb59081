"""Sweeps through the Ray and submitit launchers give exactly the joblib launcher's results.

Marker ``cluster``: ``make test-cluster`` installs ``.[cluster]`` and runs these. A Ray head
bound to 127.0.0.1 is started here (and stopped), and ``hydra/launcher=ray_cluster`` joins it by
address, as it would a remote head; ``hydra/launcher=submitit_local`` runs the jobs through
submitit's local executor; ``hydra/launcher=local`` (joblib, as ``make figN``) is the reference.
Each runs the same two-case Fig. 2 sweep and two-seed smoke training sweep. Slurm cannot run
here: its config is followed as far as the batch script that submitit would hand to sbatch.
"""

from __future__ import annotations

import json
import secrets
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pandas as pd
import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig
from safetensors.torch import load_file

from tests.helpers import CONF, ROOT
from tests.test_experiments import run_cli

pytestmark = pytest.mark.cluster

TINY_FIG2 = ("++params.steps=40", "++params.map_points=5")  # all 26 lattice targets reached
FIGURE_SWEEP = ("microbot_rl.cli.reproduce", "-m", "figure=fig2", "stage=compute", "case=maps,lattice", *TINY_FIG2)
TRAINING_SWEEP = ("microbot_rl.cli.train", "-m", "experiment=smoke", "seed=0,1")
LAUNCHERS = {
    "joblib": ("hydra/launcher=local",),
    "ray": ("hydra/launcher=ray_cluster",),  # + the head's address
    "submitit": ("hydra/launcher=submitit_local",),
}
#: Every job single-threaded whatever runs it (as ``make figN``), and Ray on loopback only: with
#: RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 Ray takes 127.0.0.1, not the machine's outward address,
#: as the node's address, and its servers listen there.
ENVIRONMENT = {
    "OMP_NUM_THREADS": "1",
    "NUMBA_NUM_THREADS": "1",
    "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0",
    "RAY_USAGE_STATS_ENABLED": "0",
}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def accepts(address: str) -> bool:
    host, port = address.split(":")
    with socket.socket() as s:
        return s.connect_ex((host, int(port))) == 0


@pytest.fixture(scope="module")
def environment() -> Iterator[None]:
    """:data:`ENVIRONMENT`, and a token of this module's own for Ray's token authentication."""
    with pytest.MonkeyPatch.context() as mp:
        for key, value in {**ENVIRONMENT, "RAY_AUTH_TOKEN": secrets.token_hex(32)}.items():
            mp.setenv(key, value)
        yield


class RayHead:
    """A one-node Ray cluster: ``ray start --head --block`` on 127.0.0.1 (its log, its address)."""

    def __init__(self, temp_dir: Path) -> None:
        self.temp_dir = temp_dir
        self.address = f"127.0.0.1:{free_port()}"
        self.log = temp_dir / "head.log"
        # --block: the command stays up and takes the processes it started down with it.
        args = [
            "start",
            "--head",
            "--block",
            "--node-ip-address=127.0.0.1",
            f"--port={self.address.split(':')[1]}",
            f"--ray-client-server-port={free_port()}",
            f"--dashboard-agent-listen-port={free_port()}",
            "--include-dashboard=false",
            "--num-cpus=2",
            "--object-store-memory=100000000",
            "--disable-usage-stats",
            f"--temp-dir={temp_dir}",
        ]
        with self.log.open("w") as log:
            self.process = subprocess.Popen(
                [sys.executable, "-m", "ray.scripts.scripts", *args],
                stdout=log,
                stderr=subprocess.STDOUT,
                cwd=ROOT,
            )

    def wait_started(self, timeout_s: float = 180) -> None:
        deadline = time.monotonic() + timeout_s
        while "block forever" not in self.log.read_text():
            assert self.process.poll() is None, self.log.read_text()[-3000:]
            assert time.monotonic() < deadline, self.log.read_text()[-3000:]
            time.sleep(1)

    def stop(self) -> None:
        self.process.terminate()
        try:
            self.process.wait(timeout=60)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()

    def worker_logs(self) -> str:
        return "".join(p.read_text(errors="replace") for p in self.temp_dir.glob("session_*/logs/worker-*.out"))


@pytest.fixture(scope="module")
def ray_head(environment) -> Iterator[RayHead]:
    # Short: Ray's socket paths under it must fit in 107 bytes.
    head = RayHead(Path(tempfile.mkdtemp(prefix="ray", dir="/tmp")))
    try:
        head.wait_started()
        yield head
    finally:
        head.stop()
        assert not accepts(head.address), "the Ray head still listens"
        shutil.rmtree(head.temp_dir, ignore_errors=True)


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory, ray_head: RayHead) -> Callable[[str], Path]:
    """``sweeps(launcher)``: the directory where the launcher ran both sweeps (once a module):
    ``fig2/`` (aggregated), ``fig2_jobs/``, ``train/<job>/``."""
    done: dict[str, Path] = {}
    scenes = tmp_path_factory.mktemp("scenes")

    def run(launcher: str) -> Path:
        if launcher not in done:
            out = tmp_path_factory.mktemp(launcher)
            chosen = LAUNCHERS[launcher]
            if launcher == "ray":
                chosen += (f"hydra.launcher.ray.init.address={ray_head.address}",)
            common = (f"paths.scene_dir={scenes}",)
            run_cli(*FIGURE_SWEEP, *chosen, *common, f"out_dir={out / 'fig2'}", f"hydra.sweep.dir={out / 'fig2_jobs'}")
            run_cli("microbot_rl.cli.reproduce", "figure=fig2", "stage=aggregate", f"out_dir={out / 'fig2'}", *TINY_FIG2)
            proc = run_cli(*TRAINING_SWEEP, *chosen, *common, f"hydra.sweep.dir={out / 'train'}")
            (out / "train.out").write_text(proc.stdout + proc.stderr)
            done[launcher] = out
        return done[launcher]

    return run


def test_the_ray_head_is_one_node_on_loopback(ray_head: RayHead):
    script = (
        f"import json, ray; ray.init(address='{ray_head.address}', logging_level='ERROR'); "
        "print(json.dumps([[n['NodeManagerAddress'], n['Alive'], n['Resources']['CPU']] "
        "for n in ray.nodes()]))"
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=True)
    assert json.loads(proc.stdout.splitlines()[-1]) == [["127.0.0.1", True, 2.0]]


@pytest.mark.parametrize("launcher", ["ray", "submitit"])
def test_a_figure_sweep_gives_the_joblib_tables(launcher: str, sweeps):
    reference, got = sweeps("joblib") / "fig2", sweeps(launcher) / "fig2"
    tables = sorted(str(p.relative_to(reference)) for p in reference.rglob("*.csv"))
    assert {"metrics.csv", "cases/lattice.traj.csv", "cases/maps.maps.csv"} <= set(tables)
    assert sorted(str(p.relative_to(got)) for p in got.rglob("*.csv")) == tables
    for table in tables:  # trajectories with Brownian noise included: the same numbers, bit for bit
        assert (got / table).read_bytes() == (reference / table).read_bytes(), table
    metrics = pd.read_csv(got / "metrics.csv")
    assert len(metrics) == 26 and metrics.arrived.all()  # a table with something in it


def training_runs(sweep: Path) -> list[tuple[pd.DataFrame, dict, dict[str, torch.Tensor]]]:
    """Each job's learning curve and final evaluation (less wall-clock times) and weights."""
    runs = []
    for job in ("0", "1"):
        run = sweep / "train" / job
        curve = pd.read_csv(run / "learning_curve.csv").drop(columns="wall_s")
        final = json.loads((run / "summary.json").read_text())["final_eval"]
        final.pop("wall_s")
        runs.append((curve, final, load_file(run / "policy.safetensors")))
    return runs


def assert_same_weights(a: dict[str, torch.Tensor], b: dict[str, torch.Tensor]) -> None:
    assert a.keys() == b.keys()
    for key in a:
        assert torch.equal(a[key], b[key]), key


@pytest.mark.parametrize("launcher", ["ray", "submitit"])
def test_a_training_sweep_gives_the_joblib_runs(launcher: str, sweeps):
    reference, got = training_runs(sweeps("joblib")), training_runs(sweeps(launcher))
    for (curve, final, weights), ref in zip(got, reference, strict=True):
        pd.testing.assert_frame_equal(curve, ref[0])
        assert final == ref[1]
        assert_same_weights(weights, ref[2])
    # The two seeds did train different policies: the comparison is not of one run with itself.
    with pytest.raises(AssertionError):
        assert_same_weights(got[0][2], got[1][2])


def test_the_jobs_ran_where_the_launcher_sent_them(sweeps, ray_head: RayHead):
    def jobs(launcher: str) -> list[str]:
        return [f"Logging to {sweeps(launcher) / 'train' / job}" for job in ("0", "1")]

    # Ray: the head's worker processes printed the jobs' output.
    assert all(line in ray_head.worker_logs() for line in jobs("ray"))
    # submitit: each job's output is in its own log under the sweep's .submitit/.
    logs = "".join(p.read_text() for p in (sweeps("submitit") / "train").glob(".submitit/*/*.out"))
    assert all(line in logs for line in jobs("submitit"))


def slurm_config(tmp_path: Path, *overrides: str) -> DictConfig:
    """``reproduce`` with ``hydra/launcher=slurm``, its ``hydra`` node kept and resolvable."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose(
            "reproduce",
            return_hydra_config=True,
            overrides=["hydra/launcher=slurm", f"hydra.sweep.dir={tmp_path}", *overrides],
        )
    HydraConfig.instance().set_config(cfg)
    return cfg


def test_the_slurm_config_becomes_the_batch_script_a_user_asks_for(tmp_path, monkeypatch):
    import submitit
    from hydra.utils import instantiate

    assert slurm_config(tmp_path).hydra.launcher.partition is None  # the cluster's default
    cfg = slurm_config(tmp_path, "hydra.launcher.partition=short", "hydra.launcher.timeout_min=90", "hydra.launcher.mem_gb=8")
    launcher = instantiate(cfg.hydra.launcher)
    launcher.setup(hydra_context=None, task_function=None, config=cfg)
    # No Slurm here: submitit is told srun exists, and the launcher stops where it would submit.
    monkeypatch.setattr(submitit.SlurmExecutor, "affinity", classmethod(lambda cls: 1))
    executors = []

    def submit(executor, *args):
        executors.append(executor)
        raise InterruptedError("submitted")

    monkeypatch.setattr(submitit.AutoExecutor, "map_array", submit)
    with pytest.raises(InterruptedError, match="submitted"):
        launcher.launch([["case=R50_f5"], ["case=R50_f10"]], initial_job_idx=0)
    slurm = executors[0]._executor
    assert slurm.parameters["array_parallelism"] == 64
    script = slurm._make_submission_file_text(slurm._submitit_command_str, "uid")
    for line in (
        "#SBATCH --partition=short",
        "#SBATCH --time=90",
        "#SBATCH --cpus-per-task=1",
        "#SBATCH --mem=8GB",
        "#SBATCH --nodes=1",
        "#SBATCH --ntasks-per-node=1",
        "export OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1",
    ):
        assert line in script.splitlines(), line
    assert Path(slurm.folder).is_relative_to(tmp_path / ".submitit")
