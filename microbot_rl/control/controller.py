"""The controller protocol every low-level steering rule implements."""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Controller(Protocol):
    """Maps the batch state and targets to actions ``(N, 2)`` in ``[-1, 1]``."""

    needs_voxels: bool

    def reset(self, pos: np.ndarray) -> None:
        """A new batch of robots starts at ``pos`` (a controller with memory forgets)."""

    def act(self, pos: np.ndarray, ori: np.ndarray, voxels: np.ndarray | None, targets: np.ndarray) -> np.ndarray: ...
