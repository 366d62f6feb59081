import json
import os
import shutil
from pathlib import Path

# numba's thread pool is sized once per process, at its first parallel kernel, and the CLI
# modules default it to one thread; the suite fixes it before anything runs, so a bare
# `pytest` gets the pool `make test` sets (NUMBA_NUM_THREADS=2) instead of a clash between them.
os.environ.setdefault("NUMBA_NUM_THREADS", "2")

import numpy as np
import pytest
from filelock import FileLock

from microbot_rl import FreeSpace, Scene, StraightVessel, place_rbcs
from tests.helpers import SmokeTraining, smoke_cfg


@pytest.fixture(scope="session")
def free_scene() -> Scene:
    return Scene(FreeSpace())


@pytest.fixture(scope="session")
def r25_scene() -> Scene:
    """R25 H100 at the paper's 11.6 %."""
    return place_rbcs(StraightVessel(25.0, 100.0), 0.116, seed=11)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)


@pytest.fixture(scope="session")
def smoke_training(request: pytest.FixtureRequest, tmp_path_factory) -> SmokeTraining:
    """``experiment=smoke ship=true``, trained once per test session: pytest-xdist workers
    share one run through a file lock. Read-only for the tests that use it."""
    from microbot_rl.nav.training import train

    base = tmp_path_factory.getbasetemp()
    if hasattr(request.config, "workerinput"):  # an xdist worker: share with the others
        base = base.parent
    root = base / "smoke_training"
    with FileLock(str(base / "smoke_training.lock")):
        if not (root / "done").is_file():
            shutil.rmtree(root, ignore_errors=True)  # a worker that died mid-run left this
            root.mkdir()
            train(smoke_cfg(root, "ship=true", f"ship_dir={root / 'ship'}"), root / "run")
            (root / "done").touch()
    summary = json.loads((root / "run" / "summary.json").read_text())
    return SmokeTraining(root / "run", root / "ship", summary)


@pytest.fixture(scope="session")
def smoke_policy_dir(smoke_training: SmokeTraining) -> Path:
    """A shipped policy directory (``policy.safetensors``, ``config.yaml``, ...) from the smoke run."""
    return smoke_training.ship
