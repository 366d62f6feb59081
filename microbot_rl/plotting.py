"""Headless matplotlib and reproducible figure files, shared by training curves and figures."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # figures are written to files; no display is ever needed
import matplotlib.pyplot as plt

from microbot_rl.io import atomic_write

#: Fixed metadata, so the same figure drawn twice is the same file (no creation date).
_METADATA = {"png": {"Software": None}, "pdf": {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None}}


def save_figure(fig, path: str | os.PathLike, also: tuple[str, ...] = ()) -> None:
    """Write ``fig`` atomically (format from the suffix, plus the ``also`` formats beside it),
    with fixed metadata so redrawing the same data leaves the files byte for byte unchanged,
    and close it."""
    path = Path(path)
    for p in [path, *(path.with_suffix("." + ext) for ext in also)]:
        fmt = p.suffix[1:]
        atomic_write(
            p, lambda t, fmt=fmt: fig.savefig(t, format=fmt, dpi=130, bbox_inches="tight", metadata=_METADATA.get(fmt))
        )
    plt.close(fig)
