"""Path-following metrics: DTW deviation (paper Eq. 3) and progress speeds.

Dynamic time warping is dtaidistance's C implementation (``dtw_ndim``): a maintained library,
O(n m) in compiled code, where a Python DTW over the ~3000 x 3000 point pairs of a patrol
would take minutes.
"""

from __future__ import annotations

import numpy as np
from dtaidistance import dtw_ndim


def dtw_deviation(trajectory: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Pointwise deviation ``Delta_i = min_{j aligned to i} |r_i - T_j|`` (a) after aligning the
    trajectory ``(n, 3)`` to the path samples ``(m, 3)`` by dynamic time warping."""
    a = np.ascontiguousarray(trajectory, dtype=np.double)
    b = np.ascontiguousarray(path, dtype=np.double)
    pairs = np.asarray(dtw_ndim.warping_path(a, b, use_c=True))
    dist = np.linalg.norm(a[pairs[:, 0]] - b[pairs[:, 1]], axis=1)
    out = np.full(len(a), np.inf)
    np.minimum.at(out, pairs[:, 0], dist)
    return out


def progress_slope(t: np.ndarray, progress: np.ndarray) -> float:
    """Least-squares slope of progress (a) against time (tau)."""
    t = np.asarray(t, dtype=np.float64)
    if len(t) < 2:
        return float("nan")
    return float(np.polyfit(t, np.asarray(progress, dtype=np.float64), 1)[0])
