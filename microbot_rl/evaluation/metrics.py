"""Every trajectory metric a table reports, each a named, tested function.

Trajectories are positions ``(T + 1, 3)`` of one robot (or ``(T + 1, N, 3)`` for a batch) at
control steps ``0 .. T``; times are ``step * t_c`` (tau); lengths in a.

Dynamic time warping is dtaidistance's C implementation (``dtw_ndim``): a maintained library,
O(n m) in compiled code, where a Python DTW over the ~3000 x 3000 point pairs of a patrol
would take minutes. Nearest path samples use scipy's ``cKDTree``.
"""

from __future__ import annotations

import numpy as np
from dtaidistance import dtw_ndim
from scipy.spatial import cKDTree


def first_arrival(traj: np.ndarray, targets: np.ndarray, threshold: float) -> np.ndarray:
    """Control step of first arrival (inf-norm distance ``< threshold``) per robot, ``-1`` if
    never.

    :param traj: ``(T + 1, N, 3)`` positions
    :param targets: ``(N, 3)`` point targets
    """
    arrived = np.max(np.abs(traj[1:] - targets[None]), axis=2) < threshold
    return np.where(arrived.any(axis=0), arrived.argmax(axis=0) + 1, -1)


def reached_end(traj: np.ndarray, end: np.ndarray, tolerance: float) -> tuple[bool, int]:
    """Success on a path: did the robot come within ``tolerance`` (a, Euclidean) of the path's
    ``end``, and at which step (``-1`` if never)? The same rule in compute and aggregate."""
    d = np.linalg.norm(np.asarray(traj) - np.asarray(end), axis=-1)
    hit = d < tolerance
    return bool(hit.any()), int(np.argmax(hit)) if hit.any() else -1


def passed_within(traj: np.ndarray, point: np.ndarray, tolerance: float) -> tuple[bool, int]:
    """Delivery past a point: did the straight move between two control steps come within
    ``tolerance`` (a, Euclidean) of ``point``, and at the end of which step (``-1`` if never)?
    Unlike :func:`reached_end` it counts a robot that a fast flow carries through the tolerance
    ball between two steps (at 2.5 v_sp a step is 5 a, most of the ball's 6 a); a robot within
    it at step 0 arrives at step 0."""
    traj = np.asarray(traj, dtype=np.float64)
    point = np.asarray(point, dtype=np.float64)
    if np.linalg.norm(traj[0] - point) < tolerance:
        return True, 0
    a, b = traj[:-1], traj[1:]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", point - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 1.0)
    hit = np.linalg.norm(a + t[:, None] * d - point, axis=1) < tolerance
    return (True, int(np.argmax(hit)) + 1) if hit.any() else (False, -1)


def path_progress(traj: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """Arc length (a) along the path (``samples`` at equal spacing) of the sample nearest each
    position: how far along the path the robot has come."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(samples, axis=0), axis=1))])
    _, idx = cKDTree(samples).query(np.asarray(traj).reshape(-1, 3))
    return s[idx].reshape(np.shape(traj)[:-1])


def progress_slope(t: np.ndarray, progress: np.ndarray) -> float:
    """Least-squares slope of progress (a) against time (tau)."""
    t = np.asarray(t, dtype=np.float64)
    if len(t) < 2:
        return float("nan")
    return float(np.polyfit(t, np.asarray(progress, dtype=np.float64), 1)[0])


def speed_ratio(traj: np.ndarray, samples: np.ndarray, t_c: float, v_sp: float, stop: int | None = None) -> float:
    """Speed of progress along the path over ``v_sp``: the fitted slope of
    :func:`path_progress` against time up to step ``stop`` (arrival; the whole trajectory if
    None). A robot moving at ``v_sp`` exactly along the path scores 1."""
    traj = np.asarray(traj)[: None if stop is None else stop + 1]
    t = np.arange(len(traj)) * t_c
    return progress_slope(t, path_progress(traj, samples)) / v_sp


def elevation_speed_ratio(traj: np.ndarray, samples: np.ndarray, t_c: float, v_sp: float, stop: int | None = None) -> float:
    """Rise rate ``dz/dt`` (fitted up to ``stop``) over the optimum ``v_sp dz/ds``: the rise of
    a robot moving at ``v_sp`` exactly along the path (Fig. 4)."""
    s = np.sum(np.linalg.norm(np.diff(samples, axis=0), axis=1))
    optimal = v_sp * (samples[-1, 2] - samples[0, 2]) / s
    traj = np.asarray(traj)[: None if stop is None else stop + 1]
    t = np.arange(len(traj)) * t_c
    return progress_slope(t, traj[:, 2]) / optimal


def dtw_deviation(trajectory: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Pointwise deviation ``Delta_i = min_{j aligned to i} |r_i - T_j|`` (a) after aligning the
    trajectory ``(n, 3)`` to the path samples ``(m, 3)`` by dynamic time warping (Eq. 3)."""
    a = np.ascontiguousarray(trajectory, dtype=np.double)
    b = np.ascontiguousarray(path, dtype=np.double)
    pairs = np.asarray(dtw_ndim.warping_path(a, b, use_c=True))
    dist = np.linalg.norm(a[pairs[:, 0]] - b[pairs[:, 1]], axis=1)
    out = np.full(len(a), np.inf)
    np.minimum.at(out, pairs[:, 0], dist)
    return out


def reached_part(samples: np.ndarray, traj: np.ndarray) -> np.ndarray:
    """The samples of a path that rises monotonically in ``z`` up to the highest point the
    robot reached: what its deviation is measured against (a robot that stopped halfway is not
    compared with the rest of the path)."""
    k = int(np.searchsorted(samples[:, 2], np.max(np.asarray(traj)[:, 2])))
    return samples[: max(k, 2)]


def hovering_distance(traj: np.ndarray, target: np.ndarray, after: int) -> float:
    """Mean distance (a) from ``target`` over steps ``>= after`` (e.g. from first arrival on):
    the radius a robot circles at once it has arrived (``~ v_sp / w_max``)."""
    d = np.linalg.norm(np.asarray(traj)[after:] - np.asarray(target), axis=-1)
    return float(d.mean())
