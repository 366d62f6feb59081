"""What a result was made from: the exact command, the code's commit, library versions,
parents, and paths stored relative to the repository root (never a machine's absolute path)."""

from __future__ import annotations

import functools
import hashlib
import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

#: The repository root (the directory holding ``conf/`` and ``results/``).
REPO_ROOT = Path(__file__).resolve().parents[1]

_LIBRARIES = (
    "microbot_rl",
    "numpy",
    "numba",
    "scipy",
    "torch",
    "stable-baselines3",
    "gymnasium",
    "hydra-core",
    "omegaconf",
    "dtaidistance",
    "scikit-image",
)


def relative_to_repo(path: str | os.PathLike) -> str:
    """``path`` relative to the repository root if it lies inside it, else unchanged."""
    p = Path(path).resolve()
    try:
        return p.relative_to(REPO_ROOT).as_posix()
    except ValueError:
        return str(path)


def repo_relative_paths(node: Any) -> Any:
    """``node`` (nested dicts and lists of a record) with every absolute path inside the
    repository written relative to its root (:func:`relative_to_repo`), so a record names no
    machine path; any other value is unchanged."""
    if isinstance(node, dict):
        return {k: repo_relative_paths(v) for k, v in node.items()}
    if isinstance(node, list | tuple):
        return [repo_relative_paths(v) for v in node]
    if isinstance(node, str) and os.path.isabs(node):
        return relative_to_repo(node)
    return node


def resolve_repo_path(path: str | os.PathLike) -> Path:
    """Inverse of :func:`relative_to_repo`: a relative path is taken from the repository root."""
    p = Path(path)
    return p if p.is_absolute() else REPO_ROOT / p


def _sweep_job_command() -> list[str] | None:
    """In a Hydra multirun job (run by a joblib, Ray or submitit worker, whose own command line
    says nothing), the command that reruns this one job: its entry point and overrides."""
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode
    except ImportError:
        return None
    if not HydraConfig.initialized() or HydraConfig.get().mode != RunMode.MULTIRUN:
        return None
    hc = HydraConfig.get()
    return ["python", "-m", f"microbot_rl.cli.{hc.job.name}", *hc.overrides.task]


def command_line() -> str:
    """The exact command that started this process (``sys.orig_argv``; in a sweep, the command
    of this one job), machine paths made relative to the repository root."""
    parts = []
    for a in _sweep_job_command() or sys.orig_argv:
        key, eq, val = a.partition("=")
        if eq and os.path.isabs(val):
            parts.append(f"{key}={relative_to_repo(val)}")
        elif os.path.isabs(a):
            parts.append(relative_to_repo(a) if Path(a).resolve().is_relative_to(REPO_ROOT) else Path(a).name)
        else:
            parts.append(a)
    return " ".join(parts)


def machine() -> str:
    """The machine a timing came from: the CPU model (``/proc/cpuinfo``, else ``platform``) and
    its core count, e.g. ``Intel(R) Xeon(R) Processor, 2 cores``."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores"


def git_commit() -> str | None:
    """The commit of the code that ran (``+dirty`` if the work tree had changes)."""
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=REPO_ROOT, capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO_ROOT, capture_output=True, text=True, timeout=10
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return sha + ("+dirty" if dirty else "")


def library_versions() -> dict[str, str]:
    out = {"python": sys.version.split()[0]}
    for name in _LIBRARIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    if "torch" in sys.modules:  # the build too: 2.13.0+cpu, 2.13.0+cu130 (metadata drops it)
        out["torch"] = sys.modules["torch"].__version__
    return out


def file_hash(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes (first 16 hex digits)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()[:16]


def text_hash(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@functools.cache
def source_hash() -> str:
    """SHA-256 (16 hex digits) of the package's Python sources: the code version a computed
    result depends on (a commit hash would also change with docs, and miss uncommitted edits)."""
    h = hashlib.sha256()
    package = Path(__file__).resolve().parent
    for path in sorted(package.rglob("*.py")):
        h.update(path.relative_to(package).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def provenance() -> dict[str, Any]:
    """Command, commit and library versions of this process."""
    return {"command": command_line(), "git_commit": git_commit(), "versions": library_versions()}
