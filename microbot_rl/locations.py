"""Where the package finds its Hydra configs, and which files a command reads from a checkout.

An installed wheel holds the configs as ``microbot_rl/conf`` (``setup.py`` ships the repository's
top-level ``conf/`` there); a checkout, installed editable or not, reads ``conf/`` beside the
package. The shipped policies stay in a checkout's ``results/policies/``: a command reads them
under ``paths.root`` (the current directory unless set), and
:func:`require_checkout_files` says which are missing and how to point at them.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from microbot_rl.errors import CheckoutFileMissing

_PACKAGE = Path(__file__).resolve().parent


def _config_dir() -> Path:
    for candidate in (_PACKAGE / "conf", _PACKAGE.parent / "conf"):
        if (candidate / "train.yaml").is_file():
            return candidate
    raise FileNotFoundError(
        f"microbot_rl's configs are in neither {_PACKAGE / 'conf'} (a wheel) nor {_PACKAGE.parent / 'conf'}"
    )


#: The Hydra config directory, absolute (``@hydra.main`` and ``initialize_config_dir`` take it
#: as it is, whichever directory the command runs from).
CONFIG_DIR: Path = _config_dir()
#: A checkout's files that configs name under ``paths.root`` (relative to it).
CHECKOUT_INPUTS = ("results/policies", "conf")


def _strings(node: Any, key: str) -> Iterator[tuple[str, str]]:
    from omegaconf import DictConfig, ListConfig

    if isinstance(node, DictConfig):
        for k in node:
            try:
                value = node[k]
            except Exception:  # an interpolation this command never resolves
                continue
            yield from _strings(value, f"{key}.{k}" if key else str(k))
    elif isinstance(node, ListConfig):
        for i, value in enumerate(node):
            yield from _strings(value, f"{key}[{i}]")
    elif isinstance(node, str):
        yield key, node


def missing_checkout_files(cfg: Any, keys: Sequence[str] | None = None) -> list[tuple[str, str]]:
    """``(key, path)`` for each value under ``keys`` of ``cfg`` (every key if None) that names a
    checkout's file (:data:`CHECKOUT_INPUTS` under ``paths.root``) which does not exist."""
    root = Path(cfg.paths.root).resolve()
    inputs = [root / d for d in CHECKOUT_INPUTS]
    nodes = [(k, cfg.get(k)) for k in keys] if keys is not None else [("", cfg)]
    missing = []
    for key, node in nodes:
        for name, value in _strings(node, key):
            path = Path(value)
            if path.is_absolute() and any(path.resolve().is_relative_to(d) for d in inputs) and not path.exists():
                missing.append((name, value))
    return missing


def require_checkout_files(cfg: Any, keys: Sequence[str] | None = None) -> None:
    """Raise :class:`~microbot_rl.errors.CheckoutFileMissing` if :func:`missing_checkout_files`
    finds any (before any work starts)."""
    missing = missing_checkout_files(cfg, keys)
    if missing:
        raise CheckoutFileMissing(missing, str(cfg.paths.root))
