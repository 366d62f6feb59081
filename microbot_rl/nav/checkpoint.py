"""Checkpoints that a crash, SIGKILL or Ctrl-C at any moment cannot leave inconsistent.

A checkpoint is one directory ``<root>/step_<timesteps>/`` holding ``model.zip``,
``replay_buffer.pkl`` and ``state.json`` (timesteps, curriculum episodes, noise calls, wall
clock). It is written completely under a temporary name and renamed into place, so a
``step_*`` directory is either whole or absent; :func:`latest_checkpoint` picks the newest, and
loading checks that the model's step count is the one ``state.json`` records. Older
checkpoints are pruned only after a newer one is in place.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import Any

from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from microbot_rl.errors import CheckpointError

FILES = ("model.zip", "replay_buffer.pkl", "state.json")
_STEP = re.compile(r"^step_(\d+)$")


def write_checkpoint(root: Path, model: OffPolicyAlgorithm, state: dict[str, Any], keep: int = 2) -> Path:
    """Write ``model``, its replay buffer and ``state`` as ``root/step_<n>``; keep the newest
    ``keep`` checkpoints."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    final = root / f"step_{int(model.num_timesteps):010d}"
    tmp = Path(tempfile.mkdtemp(dir=root, prefix=".writing_"))
    try:
        model.save(tmp / "model.zip")
        model.save_replay_buffer(tmp / "replay_buffer.pkl")
        (tmp / "state.json").write_text(json.dumps({**state, "timesteps": model.num_timesteps}))
        for name in FILES:  # on disk before the rename makes the directory visible
            with open(tmp / name, "rb") as f:
                os.fsync(f.fileno())
        if final.exists():
            shutil.rmtree(final)
        os.replace(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    for old in _checkpoints(root)[:-keep]:
        shutil.rmtree(old, ignore_errors=True)
    return final


def _checkpoints(root: Path) -> list[Path]:
    found = [p for p in Path(root).iterdir() if p.is_dir() and _STEP.match(p.name)]
    return sorted(found, key=lambda p: int(_STEP.match(p.name).group(1)))


def latest_checkpoint(path: str | os.PathLike) -> Path:
    """``path`` itself if it is a checkpoint (``step_*``) directory, else the newest one in it.

    :raises CheckpointError: if there is none
    """
    path = Path(path)
    if path.is_dir() and all((path / n).is_file() for n in FILES):
        return path
    found = _checkpoints(path) if path.is_dir() else []
    if not found:
        raise CheckpointError(
            f"resume = {path}: missing; expected a checkpoint directory (with {', '.join(FILES)}) "
            "or a run's checkpoint/ folder holding step_* directories"
        )
    return found[-1]


def read_state(directory: Path) -> dict[str, Any]:
    try:
        return json.loads((Path(directory) / "state.json").read_text())
    except Exception as e:
        raise CheckpointError(f"resume = {directory}: unreadable checkpoint ({e})") from e
