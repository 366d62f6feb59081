"""Paths: parametric curves ``T(q)`` sampled at equal arc length. The high-level controller
follows them; training draws random ones through a robot's start (:func:`random_path_through`)
to set targets as the controller would (:func:`point_ahead`)."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from microbot_rl.errors import check_range
from microbot_rl.world.network import VesselNetwork
from microbot_rl.world.vessel import CurvedVessel, FreeSpace, StraightVessel, Vessel


class Path(ABC):
    """A parametric curve ``T(q)``, ``q`` in ``[0, q_end]`` (lengths in a)."""

    q_end: float

    @abstractmethod
    def point(self, q: np.ndarray) -> np.ndarray:
        """``T(q)``, shape ``(..., 3)``."""

    def sample(self, spacing: float = 0.25, oversample: int = 64) -> np.ndarray:
        """Points along the path at (nearly) equal arc-length ``spacing`` (a)."""
        check_range("Path.sample: spacing", spacing, 0.0, low_inclusive=False, argument=True)
        q = np.linspace(0.0, self.q_end, 4096 * oversample)
        pts = self.point(q)
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        targets = np.arange(0.0, s[-1], spacing)
        qs = np.interp(np.append(targets, s[-1]), s, q)
        return self.point(qs)

    def length(self) -> float:
        pts = self.sample(0.05)
        return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


class StraightPath(Path):
    """Segment from ``start`` to ``end`` (e.g. the vessel axis, bottom to top)."""

    def __init__(self, start, end) -> None:
        self.start = np.asarray(start, dtype=np.float64)
        self.end = np.asarray(end, dtype=np.float64)
        self.q_end = 1.0

    def point(self, q):
        q = np.asarray(q, dtype=np.float64)[..., None]
        return self.start + q * (self.end - self.start)


class CenterlinePath(Path):
    """The axis of a :class:`~microbot_rl.world.vessel.CurvedVessel`, ``z_start`` to ``z_end``."""

    def __init__(self, vessel: CurvedVessel, z_start: float = 1.0, z_end: float | None = None):
        self.vessel = vessel
        self.z_start = z_start
        self.q_end = (vessel.length if z_end is None else z_end) - z_start

    def point(self, q):
        return self.vessel.centreline(self.z_start + np.asarray(q, dtype=np.float64))


class PatrolPath(Path):
    """Paper Eq. 2: ``x = R0 cos(k2 q) cos(k3 q)``, ``y = R0 cos(k2 q) sin(k3 q)``, ``z = k1 q``.

    Defaults are the paper's (``k1 = 5``, ``k2 = 5``, ``k3 = 7``, ``R0 = 45``), for the R = 50
    vessel; ``z_end`` (a) sets ``q_end = z_end / k1``.
    """

    def __init__(
        self, z_end: float, r0: float = 45.0, k1: float = 5.0, k2: float = 5.0, k3: float = 7.0, z_start: float = 0.0
    ) -> None:
        self.r0, self.k1, self.k2, self.k3 = r0, k1, k2, k3
        self.z_start = z_start
        self.q_end = check_range("PatrolPath: z_end", z_end, z_start, low_inclusive=False, argument=True) / k1

    def point(self, q):
        q = np.asarray(q, dtype=np.float64)
        r = self.r0 * np.cos(self.k2 * q)
        return np.stack([r * np.cos(self.k3 * q), r * np.sin(self.k3 * q), self.z_start + self.k1 * q], axis=-1)


class PolylinePath(Path):
    """A path through ``points`` (e.g. a planned route), parametrised by arc length ``q``."""

    def __init__(self, points) -> None:
        pts = np.asarray(points, dtype=np.float64)
        keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-12])
        self.points = pts[keep]
        seg = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        self.s = np.concatenate([[0.0], np.cumsum(seg)])
        self.q_end = float(self.s[-1])

    def point(self, q):
        q = np.asarray(q, dtype=np.float64)
        if len(self.points) == 1:
            return np.broadcast_to(self.points[0], (*q.shape, 3)).copy()
        return np.stack([np.interp(q, self.s, self.points[:, d]) for d in range(3)], axis=-1)


def _axis_point(vessel: Vessel, z: np.ndarray) -> np.ndarray:
    if isinstance(vessel, CurvedVessel):
        return vessel.centreline(z)
    z = np.asarray(z, dtype=np.float64)
    return np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=-1)


def _lumen_radius(vessel: Vessel, z: np.ndarray) -> np.ndarray:
    if isinstance(vessel, CurvedVessel):
        return vessel.radius_at(z)
    return np.full(np.shape(z), float(vessel.radius))


def random_path_through(
    vessel: Vessel,
    point: np.ndarray,
    rng: np.random.Generator,
    length: float = 60.0,
    helix_fraction: float = 0.5,
    max_turn_rate: float = 1.4,
    spacing: float = 0.25,
) -> PolylinePath:
    """A random path of the kinds the high-level controller follows, from ``point`` on.

    In a vessel it runs along the axis, up or down at random: with probability
    ``1 - helix_fraction`` parallel to the axis (a straight or centreline path, shifted to pass
    through ``point``), otherwise a helix about the axis through ``point``, turning at a rate
    uniform in ``[-max_turn_rate, max_turn_rate]`` rad per a of axial travel (the patrol of
    Fig. 4 turns at ``k3 / k1 = 1.4``), its radius scaled with the lumen's. In free space it is
    a straight line in a uniformly random direction. The path stops at the vessel's ends. In a
    vessel network it starts at the foot of ``point`` on the centreline of the piece it lies in
    and runs along the centrelines, up or down at random, into a uniformly random other edge at
    each junction, until an inlet or outlet or ``length`` (no helices there).

    :param length: axial extent (a) of the path before it is cut at the vessel's ends (in
        free space its length)
    :param spacing: arc-length resolution of the returned polyline (a)
    """
    point = np.asarray(point, dtype=np.float64)
    if isinstance(vessel, VesselNetwork):
        return _network_path(vessel, point, rng, length, spacing)
    if not isinstance(vessel, (FreeSpace, StraightVessel, CurvedVessel)):
        raise TypeError(f"random_path_through: no axis known for {type(vessel).__name__}")
    if isinstance(vessel, FreeSpace):
        d = rng.normal(size=3)
        return PolylinePath(point + np.outer(np.arange(0.0, length, spacing), d / np.linalg.norm(d)))
    sign = rng.choice((-1.0, 1.0))
    z0 = point[2]
    c0 = _axis_point(vessel, z0)
    rel = point - c0
    r0 = float(np.hypot(rel[0], rel[1]))
    rate = rng.uniform(-max_turn_rate, max_turn_rate) if rng.random() < helix_fraction else 0.0
    # axial step that keeps the helix's arc-length step near ``spacing``
    dz = spacing / np.sqrt(1.0 + (rate * r0) ** 2)
    z = z0 + sign * np.arange(0.0, length + dz, dz)
    z = z[(z >= 0.0) & (z <= vessel.length)]
    phase = np.arctan2(rel[1], rel[0]) + rate * (z - z0)
    r = r0 * _lumen_radius(vessel, z) / _lumen_radius(vessel, z0)
    lateral = np.stack([r * np.cos(phase), r * np.sin(phase), np.zeros_like(z)], axis=-1)
    return PolylinePath(_axis_point(vessel, z) + lateral)


def _network_path(network: VesselNetwork, point: np.ndarray, rng: np.random.Generator, length: float, spacing: float):
    """:func:`random_path_through` in a network: a random walk along its centrelines from the
    foot of ``point``, at most ``length`` (a) of arc, sampled every ``spacing`` (a)."""
    piece, t, _, _ = network.locate(point[None])
    if piece[0] < 0:
        raise ValueError(f"random_path_through: {point.tolist()} lies outside the network's lumen")
    edge = int(network.piece_edge[piece[0]])
    m = int(piece[0]) - int(np.flatnonzero(network.piece_edge == edge)[0])  # the piece's first vertex in its edge
    verts = network.centreline(edge)
    forward = bool(rng.random() < 0.5)
    points = [verts[m] + t[0] * (verts[m + 1] - verts[m]), *(verts[m + 1 :] if forward else verts[m::-1])]
    node = int(network.edges[edge, 1 if forward else 0])
    travelled = float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
    terminals = set(network.inlets.tolist()) | set(network.outlets.tolist())
    while travelled < length and node not in terminals:
        others = [e for e in np.flatnonzero((network.edges == node).any(axis=1)) if e != edge]
        if not others:
            break
        edge = int(rng.choice(others))
        verts = network.centreline(edge)
        if network.edges[edge, 0] != node:
            verts = verts[::-1]
        node = int(network.edges[edge, 1] if network.edges[edge, 0] == node else network.edges[edge, 0])
        points.extend(verts[1:])
        travelled += float(np.sum(np.linalg.norm(np.diff(verts, axis=0), axis=1)))
    path = PolylinePath(points)
    return PolylinePath(path.point(np.append(np.arange(0.0, min(path.q_end, length), spacing), min(path.q_end, length))))


def point_ahead(samples: np.ndarray, start: np.ndarray, d_s: float) -> np.ndarray:
    """Algorithm 1's target for a robot at ``start``: the first of a path's ``samples``
    (``(N, 3)``, in order) at least ``d_s`` (a) from it, or the path's end."""
    far = np.linalg.norm(samples - np.asarray(start), axis=1) >= d_s
    return samples[int(np.argmax(far))] if far.any() else samples[-1]
