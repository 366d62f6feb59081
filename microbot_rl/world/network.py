"""Vessel networks: a lumen built from a graph of centrelines, a tree generator and file formats.

All lengths are in robot radii ``a`` (1 a = 0.5 µm).

**Graph.** Nodes with 3-D positions; edges ``(i, j)``, each with a centreline from node ``i``
through optional interior points to node ``j`` and a radius at every centreline vertex (one
number for a constant radius). Consecutive vertices of a centreline make the network's straight
*pieces*; a curved edge is the polyline of its points. The graph must be connected.

**Lumen (exact).** Piece ``k`` runs from ``A`` to ``B`` (length ``L``, unit axis ``u``) with
radius ``r_A`` at ``A`` and ``r_B`` at ``B``. Its *round cone* is the union of the balls of radius
``r(t) = r_A + t (r_B - r_A)`` centred at ``A + t (B - A)``, ``t`` in ``[0, 1]``: the convex hull
of the end balls. Its exact signed distance ``d_k(x)`` (negative inside) follows in the half-plane
of ``h = (x - A) . u`` and ``q`` = distance from the axis, with ``sin a = (r_A - r_B) / L``::

    |x - A| - r_A              if h cos a - q sin a < 0           (the ball at A)
    |x - B| - r_B              if h cos a - q sin a > L cos a     (the ball at B)
    h sin a + q cos a - r_A    otherwise                          (the tangent cone)

(when ``|r_A - r_B| >= L`` the larger end ball holds the other and ``d_k`` is its distance).

**Ends.** Each inlet and outlet (a node of degree 1) closes its edge with the plane through the
node perpendicular to the edge's piece there, normal ``n`` into the lumen; the plane bounds every
piece of that edge and no other. A node of degree 1 that is neither inlet nor outlet is a closed,
rounded dead end (its ball). By default the inlet is the node of degree 1 whose edge has the
largest radius, and every other node of degree 1 is an outlet.

**Inside test** (:meth:`Vessel.outside` is its negation). A point ``x`` is inside the lumen
shrunk by ``wall_pad`` and ``end_pad`` iff some piece ``k`` has::

    d_k(x) <= -wall_pad   and   n . (x - P) >= end_pad   for each end plane (P, n) of piece k

For ``wall_pad`` below the radii this is the union over pieces of the balls of radius
``r(t) - wall_pad`` along each piece, cut by the end planes moved in by ``end_pad``: the ends act
like the straight vessel's closed ends. With the default ``wall_pad = 1``, ``end_pad = 0`` a robot
centre is inside iff the robot's ball lies in one piece (behind its end planes); a ball that
would fit only across two pieces near a junction's crease counts as outside, so the test is
conservative and exact. ``d_k`` and the planes are 1-Lipschitz, so :meth:`Vessel.slope` is 0.

**Junctions.** Where edges meet, each piece ends in the ball of its own radius at the node, so
the lumen there is the union of the cones, joined by spherical blends; the lumen radius at a node
is the largest of its edges' radii there. The joints of a curved edge's polyline are such balls
too, so the lumen has no gaps or kinks on the outside of a bend.

**Junction rule** (:meth:`VesselNetwork.locate`, :func:`locate_one`): a lumen point belongs to
the piece, among those whose round cone (cut by its end planes) holds it, with the smallest
``q / Q(h)``: its radial distance from the piece's axis over the cone's cross-section radius
there (:func:`~microbot_rl.world.round_cones.cross_radius`: ``(r_A - h sin a) / cos a`` on the
tangent cone, the end balls' caps beyond). ``locate`` returns that piece, ``t = clamp(h / L, 0,
1)``, the point's offset perpendicular to the axis and ``Q(h)``; piece -1 iff the point is
outside with no padding.

**Volume.** ``int clamp(1/2 + G(x) / s, 0, 1) dx`` by the midpoint rule on a grid of spacing
``s = min(1 a, smallest radius / 12)``, with ``G`` the largest over pieces of the depth
``min(-d_k, distances past the end planes)`` (:func:`~microbot_rl.world.round_cones.network_depth`):
a smoothed indicator whose error is second order in ``s`` (a cylinder comes within 0.05 %).

The parameter vector (:mod:`microbot_rl.world.round_cones`) lists, per cell of a uniform grid,
the pieces that come near it, so a query tests a few pieces, not all of them.

**Files** (:func:`load_network`): JSON (``.json``, the schema in :data:`JSON_SCHEMA` and
``docs/network_format.md``) and VTK polydata centrelines (``.vtp``, legacy ``.vtk``) with a point
radius array, e.g. VMTK's ``MaximumInscribedSphereRadius``, read with the ``vtk`` package (meshio
5.3 reads neither polydata format). :func:`bifurcating_tree` generates trees by Murray's law.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit, prange

from microbot_rl.errors import ConfigError, NetworkError, check_int, check_range
from microbot_rl.provenance import resolve_repo_path
from microbot_rl.world.round_cones import PIECE, locate_one, network_depth, pack
from microbot_rl.world.spec import WorldSpec, check_placement
from microbot_rl.world.vessel import NETWORK, Vessel, register_vessel

__all__ = [
    "EXAMPLE_NETWORK",
    "EXAMPLE_TREE",
    "JSON_SCHEMA",
    "TreeParams",
    "VesselNetwork",
    "bifurcating_tree",
    "load_network",
    "locate_one",
    "network_vessel",
    "network_world",
    "save_json",
    "save_vtk",
]

#: The JSON file format's name and version (``"format"``, ``"version"``).
FORMAT, VERSION = "microbot_rl.vessel_network", 1
#: The point array VMTK writes for the centreline radius.
RADIUS_ARRAY = "MaximumInscribedSphereRadius"
#: The smallest radius a network accepts: the lumen must hold the robot (radius 1 a).
MIN_RADIUS = 1.0

#: JSON schema (draft 2020-12) of a network file; lengths in a.
JSON_SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "microbot_rl vessel network",
    "type": "object",
    "required": ["nodes", "edges"],
    "additionalProperties": False,
    "properties": {
        "format": {"const": FORMAT},
        "version": {"const": VERSION},
        "name": {"type": "string", "description": "short tag for map file names"},
        "units": {"const": "a", "description": "robot radii, 1 a = 0.5 µm"},
        "nodes": {
            "type": "array",
            "minItems": 2,
            "items": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
            "description": "node positions; a node's id is its index",
        },
        "edges": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "required": ["nodes", "radius"],
                "additionalProperties": False,
                "properties": {
                    "nodes": {"type": "array", "items": {"type": "integer", "minimum": 0}, "minItems": 2, "maxItems": 2},
                    "radius": {
                        "oneOf": [
                            {"type": "number", "exclusiveMinimum": MIN_RADIUS},
                            {"type": "array", "items": {"type": "number", "exclusiveMinimum": MIN_RADIUS}, "minItems": 2},
                        ],
                        "description": "one radius, or one per centreline vertex (start node, points, end node)",
                    },
                    "points": {
                        "type": "array",
                        "items": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
                        "description": "interior centreline points from the first node to the second",
                    },
                },
            },
        },
        "inlets": {"type": "array", "items": {"type": "integer", "minimum": 0}},
        "outlets": {"type": "array", "items": {"type": "integer", "minimum": 0}},
    },
}


@njit(cache=True, parallel=True)
def _smoothed_volume(vp, low, step, dims):
    total = 0.0
    for ix in prange(dims[0]):
        x = low[0] + (ix + 0.5) * step
        part = 0.0
        for iy in range(dims[1]):
            y = low[1] + (iy + 0.5) * step
            for iz in range(dims[2]):
                g = network_depth(vp, x, y, low[2] + (iz + 0.5) * step)
                part += min(1.0, max(0.0, 0.5 + g / step))
        total += part
    return total * step**3


@njit(cache=True)
def _locate_many(vp, pts, piece, t, radial, radius):
    for i in range(pts.shape[0]):
        k, ti, rx, ry, rz, r = locate_one(vp, pts[i, 0], pts[i, 1], pts[i, 2])
        piece[i], t[i], radius[i] = k, ti, r
        radial[i, 0], radial[i, 1], radial[i, 2] = rx, ry, rz


def _as_points(value: Any, where: str, what: str) -> np.ndarray:
    """``value`` as a finite ``(k, 3)`` float array, else :class:`NetworkError`."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise NetworkError(f"{where}: {what} must be a list of [x, y, z] numbers ({e})") from None
    a = a.reshape(0, 3) if a.size == 0 else a
    if a.ndim != 2 or a.shape[1] != 3:
        raise NetworkError(f"{where}: {what} must be a list of [x, y, z] numbers, not shape {a.shape}")
    if not np.isfinite(a).all():
        raise NetworkError(f"{where}: {what} holds NaN or infinite coordinates")
    return a


@register_vessel
class VesselNetwork(Vessel):
    """A lumen built from a graph of centrelines (the geometry: :mod:`microbot_rl.world.network`).

    :param nodes: node positions, ``(N, 3)`` (a)
    :param edges: node pairs ``(E, 2)``; edge ``e`` runs from ``edges[e, 0]`` to ``edges[e, 1]``
    :param radii: per edge, one radius (a) or one per centreline vertex (start node, interior
        points, end node); each must exceed 1 a (the robot)
    :param points: per edge, its interior centreline points ``(k, 3)`` (empty or None: straight)
    :param inlets: inlet nodes (degree 1); default: the one whose edge has the largest radius
    :param outlets: outlet nodes (degree 1); default: every other node of degree 1
    :param tag: short readable tag for file names
    :param where: what the errors name (the config key or the file); not part of the network

    Attributes for flow and planning: ``nodes``, ``edges``, ``edge_radius`` (the constant radius,
    or for a varying one the Poiseuille-equivalent ``(L / int r^-4 dl)^(1/4)``), ``edge_length``
    (centreline length), ``inlets``, ``outlets``, ``degree``, ``pieces`` ``(S, 2, 3)``,
    ``piece_edge`` ``(S,)``, ``piece_radius`` ``(S, 2)``.
    """

    kind = NETWORK
    name = "network"

    def __init__(
        self,
        nodes: Any,
        edges: Any,
        radii: Sequence[float | Sequence[float]],
        points: Sequence[Any] | None = None,
        inlets: Sequence[int] | None = None,
        outlets: Sequence[int] | None = None,
        tag: str = "network",
        *,
        where: str = "world.network",
    ) -> None:
        self.tag = str(tag)
        self.nodes = _as_points(nodes, where, "nodes")
        n_nodes = len(self.nodes)
        if n_nodes < 2:
            raise NetworkError(f"{where}: a network needs at least 2 nodes, got {n_nodes}")
        self.edges = self._edges(edges, n_nodes, where)
        n_edges = len(self.edges)
        points = [None] * n_edges if points is None else list(points)
        if len(points) != n_edges or len(radii) != n_edges:
            raise NetworkError(f"{where}: {n_edges} edges but {len(radii)} radii and {len(points)} point lists")
        self.edge_points = [_as_points([] if p is None else p, where, f"edges[{e}].points") for e, p in enumerate(points)]
        self._radii_given = [
            self._radius(r, len(p) + 2, where, e) for e, (r, p) in enumerate(zip(radii, self.edge_points, strict=True))
        ]
        self.edge_radii = [
            np.full(len(p) + 2, r) if np.isscalar(r) else np.asarray(r)
            for r, p in zip(self._radii_given, self.edge_points, strict=True)
        ]
        self.degree = np.bincount(self.edges.ravel(), minlength=n_nodes)
        self._check_connected(where)
        self.edge_length, self.edge_radius = self._edge_sizes(where)
        self.inlets, self.outlets = self._terminals(inlets, outlets, where)
        self._build_pieces(where)

    # --- validation -------------------------------------------------------------------------

    @staticmethod
    def _edges(edges: Any, n_nodes: int, where: str) -> np.ndarray:
        try:
            a = np.asarray(edges, dtype=np.float64).reshape(-1, 2) if len(edges) else np.zeros((0, 2))
        except (TypeError, ValueError):
            raise NetworkError(f"{where}: edges must be pairs of node indices") from None
        if len(a) == 0:
            raise NetworkError(f"{where}: a network needs at least one edge")
        if not (np.isfinite(a).all() and (a == np.round(a)).all()):
            raise NetworkError(f"{where}: edges must be pairs of integer node indices")
        a = a.astype(np.int64)
        bad = np.flatnonzero(((a < 0) | (a >= n_nodes)).any(axis=1))
        if len(bad):
            raise NetworkError(f"{where}: edges[{bad[0]}] = {a[bad[0]].tolist()} names a node outside 0..{n_nodes - 1}")
        loops = np.flatnonzero(a[:, 0] == a[:, 1])
        if len(loops):
            raise NetworkError(f"{where}: edges[{loops[0]}] joins node {a[loops[0], 0]} to itself")
        return a

    @staticmethod
    def _radius(r: Any, n_vertices: int, where: str, e: int) -> float | np.ndarray:
        """A scalar radius as a float, a per-vertex one as an array; both finite and > 1 a."""
        if isinstance(r, (int, float, np.integer, np.floating)) and not isinstance(r, bool):
            values, out = np.array([float(r)]), float(r)
        else:
            try:
                values = out = np.asarray(r, dtype=np.float64).ravel()
            except (TypeError, ValueError):
                raise NetworkError(f"{where}: edges[{e}].radius must be a number or a list of numbers") from None
            if len(values) != n_vertices:
                raise NetworkError(
                    f"{where}: edges[{e}].radius has {len(values)} values; a list needs one per centreline vertex "
                    f"({n_vertices}: start node, {n_vertices - 2} points, end node)"
                )
        if not (np.isfinite(values).all() and (values > MIN_RADIUS).all()):
            raise NetworkError(f"{where}: edges[{e}].radius = {r!r}; every radius must be a finite number > {MIN_RADIUS} a")
        return out

    def _check_connected(self, where: str) -> None:
        n = len(self.nodes)
        adjacency: list[list[int]] = [[] for _ in range(n)]
        for i, j in self.edges:
            adjacency[i].append(j)
            adjacency[j].append(i)
        seen = np.zeros(n, dtype=bool)
        stack, seen[0] = [0], True
        while stack:
            for j in adjacency[stack.pop()]:
                if not seen[j]:
                    seen[j] = True
                    stack.append(j)
        if not seen.all():
            lost = np.flatnonzero(~seen)
            raise NetworkError(
                f"{where}: the graph is disconnected: {len(lost)} nodes (e.g. {lost[:5].tolist()}) "
                "are not reachable from node 0"
            )

    def _edge_sizes(self, where: str) -> tuple[np.ndarray, np.ndarray]:
        lengths, radii = np.empty(len(self.edges)), np.empty(len(self.edges))
        for e in range(len(self.edges)):
            verts = self.centreline(e)
            step = np.linalg.norm(np.diff(verts, axis=0), axis=1)
            if (step <= 1e-9 * (1.0 + np.abs(verts).max())).any():
                k = int(np.flatnonzero(step <= 1e-9 * (1.0 + np.abs(verts).max()))[0])
                raise NetworkError(f"{where}: edges[{e}] has two coincident centreline vertices ({k} and {k + 1})")
            r = self.edge_radii[e]
            r0, r1 = r[:-1], r[1:]
            same = np.isclose(r0, r1, rtol=1e-12, atol=0.0)
            # int r^-4 dl over a linear radius: l (r0^-3 - r1^-3) / (3 (r1 - r0))
            safe = np.where(same, 1.0, r1 - r0)
            resistance = np.where(same, step / r0**4, step * (r0**-3.0 - r1**-3.0) / (3.0 * safe))
            lengths[e] = step.sum()
            radii[e] = float(r[0]) if np.all(r == r[0]) else (lengths[e] / resistance.sum()) ** 0.25
        return lengths, radii

    def _terminals(
        self, inlets: Sequence[int] | None, outlets: Sequence[int] | None, where: str
    ) -> tuple[np.ndarray, np.ndarray]:
        ends = np.flatnonzero(self.degree == 1)
        if len(ends) == 0:
            raise NetworkError(f"{where}: the network has no node of degree 1 to be its inlet")
        given = {}
        for label, nodes in (("inlets", inlets), ("outlets", outlets)):
            if nodes is None:
                continue
            arr = np.asarray(nodes, dtype=np.int64).ravel()
            bad = [int(k) for k in arr if not (0 <= k < len(self.nodes)) or self.degree[k] != 1]
            if bad or len(set(arr.tolist())) != len(arr):
                raise NetworkError(f"{where}: {label} = {arr.tolist()}: each must be a distinct node of degree 1 (bad: {bad})")
            given[label] = arr
        if "inlets" in given and "outlets" in given and set(given["inlets"]) & set(given["outlets"]):
            raise NetworkError(f"{where}: nodes {sorted(set(given['inlets']) & set(given['outlets']))} are inlets and outlets")
        if "inlets" not in given:
            free = [int(k) for k in ends if k not in set(given.get("outlets", []))]
            if not free:
                raise NetworkError(f"{where}: every node of degree 1 is an outlet; none is left for the inlet")
            edge_of = {int(k): int(np.flatnonzero((self.edges == k).any(axis=1))[0]) for k in free}
            given["inlets"] = np.array([max(free, key=lambda k: (self.edge_radius[edge_of[k]], -k))])
        if "outlets" not in given:
            given["outlets"] = np.array([k for k in ends if k not in set(given["inlets"].tolist())], dtype=np.int64)
        return given["inlets"].astype(np.int64), given["outlets"].astype(np.int64)

    # --- geometry ---------------------------------------------------------------------------

    def centreline(self, e: int) -> np.ndarray:
        """Vertices of edge ``e``'s centreline, ``(k + 2, 3)``: start node, points, end node."""
        i, j = self.edges[e]
        return np.vstack([self.nodes[i], self.edge_points[e], self.nodes[j]])

    def _build_pieces(self, where: str) -> None:
        terminal = set(self.inlets.tolist()) | set(self.outlets.tolist())
        rows, ends, radius, owner = [], [], [], []
        for e, (i, j) in enumerate(self.edges):
            verts, r = self.centreline(e), self.edge_radii[e]
            planes = []
            for node, a, b in ((i, verts[0], verts[1]), (j, verts[-1], verts[-2])):
                if node in terminal:
                    normal = (b - a) / np.linalg.norm(b - a)
                    ahead = (verts - a) @ normal
                    ahead = np.delete(ahead, 0 if node == i else len(verts) - 1)
                    if (ahead <= 0).any():
                        raise NetworkError(
                            f"{where}: edges[{e}] bends back across the end plane at its terminal node {node}; "
                            "an edge at an inlet or outlet must stay on the lumen side of it"
                        )
                    planes.append(np.append(normal, normal @ a))
            for m in range(len(verts) - 1):
                a, b = verts[m], verts[m + 1]
                length = float(np.linalg.norm(b - a))
                sin = (r[m] - r[m + 1]) / length
                sin, cos = (math.copysign(1.0, sin), 0.0) if abs(sin) >= 1.0 else (sin, math.sqrt(1.0 - sin * sin))
                row = np.zeros(PIECE)
                row[0:3], row[3:6] = a, (b - a) / length
                row[6:12] = length, r[m], r[m + 1], sin, cos, len(planes)
                for k, plane in enumerate(planes):
                    row[12 + 4 * k : 16 + 4 * k] = plane
                rows.append(row)
                ends.append((a, b))
                radius.append((r[m], r[m + 1]))
                owner.append(e)
        self._rows = np.array(rows)
        self.pieces = np.array(ends, dtype=np.float64)
        self.piece_radius = np.array(radius, dtype=np.float64)
        self.piece_edge = np.array(owner, dtype=np.int64)
        low = np.minimum(self.pieces[:, 0] - self.piece_radius[:, :1], self.pieces[:, 1] - self.piece_radius[:, 1:]).min(
            axis=0
        )
        high = np.maximum(self.pieces[:, 0] + self.piece_radius[:, :1], self.pieces[:, 1] + self.piece_radius[:, 1:]).max(
            axis=0
        )
        self._bounds = (low, high)
        self._params = pack(self._rows, low, high)
        self._volume: float | None = None

    @property
    def params(self) -> np.ndarray:
        return self._params

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The box of the pieces' end balls (the end planes only cut it)."""
        return self._bounds[0].copy(), self._bounds[1].copy()

    def volume(self) -> float:
        """Lumen volume (a^3) by the smoothed-indicator quadrature of the module docstring."""
        if self._volume is None:
            step = min(1.0, float(self.piece_radius.min()) / 12.0)
            low, high = self.bounds()
            low, high = low - step, high + step
            dims = np.ceil((high - low) / step).astype(np.int64)
            self._volume = float(_smoothed_volume(self._params, low, step, dims))
        return self._volume

    def locate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(piece, t, radial, radius)`` of ``points`` ``(..., 3)`` by the junction rule of the
        module docstring: piece index (-1 outside the unpadded lumen), ``t`` in ``[0, 1]`` along
        it, the offset ``(..., 3)`` perpendicular to its axis (a) and its local radius (a)."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
        n = len(pts)
        piece, t, radial, radius = np.empty(n, np.int64), np.empty(n), np.empty((n, 3)), np.empty(n)
        _locate_many(self._params, pts, piece, t, radial, radius)
        shape = np.shape(points)[:-1]
        return piece.reshape(shape), t.reshape(shape), radial.reshape(*shape, 3), radius.reshape(shape)

    # --- identity ---------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": self.name,
            "nodes": self.nodes.tolist(),
            "edges": self.edges.tolist(),
            "radii": [r if isinstance(r, float) else r.tolist() for r in self._radii_given],
            "points": [p.tolist() for p in self.edge_points],
            "inlets": self.inlets.tolist(),
            "outlets": self.outlets.tolist(),
            "tag": self.tag,
        }

    def __hash__(self) -> int:
        return hash(self.digest)

    @property
    def digest(self) -> str:
        """Eight hex digits of a hash over the whole graph."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()[:8]

    def label(self) -> str:
        return f"{self.tag}_{self.digest[:6]}"

    def __repr__(self) -> str:
        return f"VesselNetwork({self.tag!r}: {len(self.nodes)} nodes, {len(self.edges)} edges, {len(self.pieces)} pieces)"


# --- the generator ------------------------------------------------------------------------------


@dataclass(frozen=True)
class TreeParams:
    """A seeded bifurcating tree (:func:`bifurcating_tree`); lengths in a, angles in degrees.

    :param generations: bifurcation levels below the root edge (``2^(g+1) - 1`` edges at most)
    :param root_radius: radius of the root edge (50 a = 25 µm)
    :param min_radius: no child is thinner: the smaller child is floored here and the larger takes
        the rest of Murray's sum; an edge that cannot feed two children this thick ends
    :param asymmetry: radius of the smaller child over the larger, in ``(0, 1]``
    :param murray_exponent: ``k`` in ``r_parent^k = sum r_child^k`` (Murray: 3)
    :param root_length: length of the root edge
    :param length_ratio: each generation's length over its parent's
    :param lengths: one length per level (root first), instead of ``root_length, length_ratio``
    :param branching_angle: angle between each child and its parent's direction
    :param plane_rotation: turn of each bifurcation plane about the child's axis from its
        parent's plane (90: alternate perpendicular planes, a 3-D tree)
    :param angle_jitter: standard deviation of the angles above, per child
    :param length_jitter: each length is scaled by ``U(1 - j, 1 + j)``
    :param bend: sagitta over chord of each child's circular arc (0: straight edges)
    :param bend_points: interior centreline points of a bent edge
    :param seed: seed of every random choice above
    """

    generations: int = 3
    root_radius: float = 50.0
    min_radius: float = 12.0
    asymmetry: float = 1.0
    murray_exponent: float = 3.0
    root_length: float = 120.0
    length_ratio: float = 0.8
    lengths: tuple[float, ...] | None = None
    branching_angle: float = 40.0
    plane_rotation: float = 90.0
    angle_jitter: float = 5.0
    length_jitter: float = 0.1
    bend: float = 0.0
    bend_points: int = 6
    seed: int = 0

    def __post_init__(self) -> None:
        check_int("world.network.generations", self.generations, 1, 6)
        check_range("world.network.min_radius", self.min_radius, MIN_RADIUS, low_inclusive=False)
        check_range("world.network.root_radius", self.root_radius, self.min_radius)
        check_range("world.network.asymmetry", self.asymmetry, 0.0, 1.0, low_inclusive=False)
        check_range("world.network.murray_exponent", self.murray_exponent, 1.0, 4.0)
        check_range("world.network.root_length", self.root_length, 0.0, low_inclusive=False)
        check_range("world.network.length_ratio", self.length_ratio, 0.0, 2.0, low_inclusive=False)
        if self.lengths is not None:
            lengths = tuple(float(v) for v in self.lengths)
            if len(lengths) != self.generations + 1:
                raise ConfigError("world.network.lengths", self.lengths, f"{self.generations + 1} lengths, the root's first")
            for i, v in enumerate(lengths):
                check_range(f"world.network.lengths[{i}]", v, 0.0, low_inclusive=False)
            object.__setattr__(self, "lengths", lengths)
        check_range("world.network.branching_angle", self.branching_angle, 0.0, 90.0, high_inclusive=False)
        check_range("world.network.plane_rotation", self.plane_rotation, -360.0, 360.0)
        check_range("world.network.angle_jitter", self.angle_jitter, 0.0, 30.0)
        check_range("world.network.length_jitter", self.length_jitter, 0.0, 0.5)
        check_range("world.network.bend", self.bend, 0.0, 0.3)
        check_int("world.network.bend_points", self.bend_points, 1, 64)
        check_int("world.network.seed", self.seed, 0)

    def level_length(self, level: int, parent: float) -> float:
        """Nominal length of an edge at ``level`` (0: the root) below a parent of length ``parent``."""
        if self.lengths is not None:
            return self.lengths[level]
        return self.root_length if level == 0 else parent * self.length_ratio

    def split(self, r: float) -> tuple[float, float] | None:
        """Radii ``(larger, smaller)`` of the two children of an edge of radius ``r`` by Murray's
        law with the floor; None if ``r`` cannot feed two children of ``min_radius``."""
        k, lo = self.murray_exponent, self.min_radius
        big = r / (1.0 + self.asymmetry**k) ** (1.0 / k)
        small = self.asymmetry * big
        if small < lo:
            if r**k < 2.0 * lo**k:
                return None
            small, big = lo, (r**k - lo**k) ** (1.0 / k)
        return big, small


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _arc(start: np.ndarray, end: np.ndarray, bulge: np.ndarray, sagitta: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` interior points of the circular arc from ``start`` to ``end`` bulging by ``sagitta``
    towards the unit ``bulge`` (normal to the chord), and the arc's unit tangent at ``end``."""
    chord = end - start
    length = float(np.linalg.norm(chord))
    c = chord / length
    rho = (length**2 / 4.0 + sagitta**2) / (2.0 * sagitta)
    beta = math.asin(min(1.0, length / (2.0 * rho)))
    centre = 0.5 * (start + end) - (rho - sagitta) * bulge
    phi = np.linspace(-beta, beta, n + 2)[1:-1]
    pts = centre + rho * (np.sin(phi)[:, None] * c + np.cos(phi)[:, None] * bulge)
    return pts, math.cos(beta) * c - math.sin(beta) * bulge


def bifurcating_tree(params: TreeParams | None = None, /, **overrides: Any) -> VesselNetwork:
    """A seeded bifurcating tree: the root edge from the origin along ``+z`` (the inlet), each
    edge splitting into two children by Murray's law (:meth:`TreeParams.split`), each child
    ``branching_angle`` off its parent's direction in the parent's bifurcation plane, the plane
    turned by ``plane_rotation`` at every level; leaves are the outlets.

    :param params: the tree's parameters (default :class:`TreeParams`); ``overrides`` replace
        some of them, e.g. ``bifurcating_tree(generations=2, seed=3)``
    """
    p = TreeParams(**{**(asdict(params) if params is not None else {}), **overrides})
    rng = np.random.default_rng(p.seed)
    angle, rotation, jitter = math.radians(p.branching_angle), math.radians(p.plane_rotation), math.radians(p.angle_jitter)

    def scaled(length: float) -> float:
        return length * rng.uniform(1.0 - p.length_jitter, 1.0 + p.length_jitter)

    phi0 = rng.normal(0.0, jitter)
    root_len = scaled(p.level_length(0, 0.0))
    nodes = [np.zeros(3), np.array([0.0, 0.0, root_len])]
    edges, radii, points = [(0, 1)], [p.root_radius], [[]]
    # growing tips: (node, direction, bifurcation-plane side, radius, nominal length)
    tips = [(1, np.array([0.0, 0.0, 1.0]), np.array([math.cos(phi0), math.sin(phi0), 0.0]), p.root_radius, root_len)]
    for level in range(1, p.generations + 1):
        grown = []
        for node, d, side, r, parent_len in tips:
            radii_c = p.split(r)
            if radii_c is None:
                continue
            normal = _unit(np.cross(d, side))
            for sign, rc in zip((1.0, -1.0), radii_c, strict=True):
                theta = angle + rng.normal(0.0, jitter)
                dc = _unit(math.cos(theta) * d + sign * math.sin(theta) * side)
                nominal = p.level_length(level, parent_len)
                end = nodes[node] + scaled(nominal) * dc
                psi = rotation + rng.normal(0.0, jitter)
                side_c = _unit(math.cos(psi) * np.cross(normal, dc) + math.sin(psi) * normal)
                interior, d_end = np.zeros((0, 3)), dc
                if p.bend > 0.0:
                    turn = rng.uniform(0.0, 2.0 * math.pi)
                    bulge = math.cos(turn) * side_c + math.sin(turn) * np.cross(dc, side_c)
                    interior, d_end = _arc(nodes[node], end, bulge, p.bend * np.linalg.norm(end - nodes[node]), p.bend_points)
                    side_c = _unit(side_c - (side_c @ d_end) * d_end)
                nodes.append(end)
                edges.append((node, len(nodes) - 1))
                radii.append(rc)
                points.append(interior.tolist())
                grown.append((len(nodes) - 1, d_end, side_c, rc, nominal))
        tips = grown
    return VesselNetwork(np.array(nodes), edges, radii, points, tag=f"tree_g{p.generations}_seed{p.seed}")


#: The shipped example: its parameters and its file (``make network-example`` rewrites both the
#: file and ``results/networks/example.png`` from them).
EXAMPLE_TREE = TreeParams(generations=3, asymmetry=0.6, seed=7, bend=0.12, bend_points=4)
EXAMPLE_NETWORK = Path(__file__).resolve().parents[1] / "data" / "networks" / "example_tree.json"


# --- files --------------------------------------------------------------------------------------


def network_to_json(network: VesselNetwork) -> dict[str, Any]:
    """The JSON document of ``network`` (:data:`JSON_SCHEMA`)."""
    d = network.to_dict()
    edges = []
    for (i, j), r, pts in zip(d["edges"], d["radii"], d["points"], strict=True):
        edge: dict[str, Any] = {"nodes": [i, j], "radius": r}
        if pts:
            edge["points"] = pts
        edges.append(edge)
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": d["tag"],
        "units": "a",
        "nodes": d["nodes"],
        "edges": edges,
        "inlets": d["inlets"],
        "outlets": d["outlets"],
    }


def save_json(network: VesselNetwork, path: str | os.PathLike) -> Path:
    """Write ``network`` as a JSON network file (floats exact: ``repr`` round-trips)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(network_to_json(network), indent=1) + "\n")
    return path


def _reject_constant(name: str) -> None:
    raise ValueError(f"{name} is not a number JSON allows")


def _load_json(path: Path) -> VesselNetwork:
    where = f"network file {path}"
    try:
        doc = json.loads(path.read_text(), parse_constant=_reject_constant)
    except (ValueError, UnicodeDecodeError) as e:
        raise NetworkError(f"{where} is not valid JSON: {e}") from None
    if not isinstance(doc, dict):
        raise NetworkError(f"{where}: the top level must be an object with 'nodes' and 'edges'")
    unknown = set(doc) - set(JSON_SCHEMA["properties"])
    missing = {"nodes", "edges"} - set(doc)
    if unknown or missing:
        raise NetworkError(f"{where}: unknown keys {sorted(unknown)} / missing keys {sorted(missing)}")
    if doc.get("format", FORMAT) != FORMAT or doc.get("version", VERSION) != VERSION or doc.get("units", "a") != "a":
        raise NetworkError(
            f"{where}: format {doc.get('format')!r} version {doc.get('version')!r}; expected {FORMAT!r} {VERSION}"
        )
    edges, radii, points = [], [], []
    if not isinstance(doc["edges"], list):
        raise NetworkError(f"{where}: 'edges' must be a list of objects")
    for e, edge in enumerate(doc["edges"]):
        if not isinstance(edge, dict) or not {"nodes", "radius"} <= set(edge) or set(edge) - {"nodes", "radius", "points"}:
            raise NetworkError(f"{where}: edges[{e}] must be an object with 'nodes', 'radius' and optional 'points'")
        edges.append(edge["nodes"])
        radii.append(edge["radius"])
        points.append(edge.get("points", []))
    return VesselNetwork(
        doc["nodes"], edges, radii, points, doc.get("inlets"), doc.get("outlets"), str(doc.get("name", path.stem)), where=where
    )


def _vtk_reader(path: Path):
    """The vtk reader for ``path``'s suffix, with an observer that collects its errors."""
    try:
        from vtkmodules.vtkIOLegacy import vtkPolyDataReader
        from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    except ImportError:
        raise NetworkError(f"network file {path}: reading VTK centrelines needs the vtk package (pip install vtk)") from None
    reader = vtkXMLPolyDataReader() if path.suffix.lower() == ".vtp" else vtkPolyDataReader()
    errors: list[str] = []
    reader.AddObserver("ErrorEvent", lambda _obj, _event: errors.append("error"))
    reader.GetExecutive().AddObserver("ErrorEvent", lambda _obj, _event: errors.append("error"))
    return reader, errors


def _load_vtk(path: Path, scale: float, radius_array: str) -> VesselNetwork:
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkObject

    where = f"network file {path}"
    reader, errors = _vtk_reader(path)
    reader.SetFileName(str(path))
    shown = vtkObject.GetGlobalWarningDisplay()
    vtkObject.GlobalWarningDisplayOff()
    try:
        reader.Update()
    finally:
        vtkObject.SetGlobalWarningDisplay(shown)
    poly = reader.GetOutput()
    if errors or poly is None or poly.GetNumberOfPoints() == 0 or poly.GetNumberOfLines() == 0:
        raise NetworkError(f"{where} is corrupt or holds no polydata lines (a centreline file: points, lines, a radius array)")
    pts = vtk_to_numpy(poly.GetPoints().GetData()).astype(np.float64) * scale
    array = poly.GetPointData().GetArray(radius_array)
    if array is None:
        names = [poly.GetPointData().GetArrayName(k) for k in range(poly.GetPointData().GetNumberOfArrays())]
        raise NetworkError(f"{where} has no point array {radius_array!r} (world.network.radius_array); it has {names}")
    radius = vtk_to_numpy(array).astype(np.float64).ravel() * scale
    lines = poly.GetLines()
    offsets, conn = vtk_to_numpy(lines.GetOffsetsArray()), vtk_to_numpy(lines.GetConnectivityArray())
    cells = [conn[offsets[k] : offsets[k + 1]].astype(np.int64) for k in range(len(offsets) - 1)]
    if not np.isfinite(pts).all():
        raise NetworkError(f"{where}: point coordinates hold NaN or infinite values")
    return _network_from_lines(pts, radius, cells, path.stem, where)


def _network_from_lines(pts: np.ndarray, radius: np.ndarray, cells: list[np.ndarray], tag: str, where: str) -> VesselNetwork:
    """A network from polylines: coincident points are merged; a point is a node where a line
    ends or where lines meet, and each line is split there into edges."""
    from scipy.spatial import cKDTree

    tol = 1e-9 * (1.0 + float(np.abs(pts).max()))
    canon = np.arange(len(pts))
    for i, j in sorted(cKDTree(pts).query_pairs(tol)):
        canon[max(i, j)] = canon[min(i, j)]
    for i in range(len(canon)):  # follow the chains to their smallest member
        canon[i] = canon[canon[i]]
    lines = []  # (merged point ids, the file's point ids: each line's own radii)
    for cell in cells:
        ids = canon[cell]
        keep = np.concatenate([[True], ids[1:] != ids[:-1]])
        if keep.sum() >= 2:
            lines.append((ids[keep], cell[keep]))
    if not lines:
        raise NetworkError(f"{where}: no line has two distinct points")
    uses = np.bincount(np.concatenate([ids for ids, _ in lines]), minlength=len(pts))
    is_node = uses > 1
    for ids, _ in lines:
        is_node[ids[[0, -1]]] = True
    index: dict[int, int] = {}
    nodes, edges, radii, points = [], [], [], []
    for ids, own in lines:
        cut = [k for k in range(len(ids)) if is_node[ids[k]]]
        for a, b in itertools.pairwise(cut):
            for k in (ids[a], ids[b]):
                if int(k) not in index:
                    index[int(k)] = len(nodes)
                    nodes.append(pts[k])
            edges.append((index[int(ids[a])], index[int(ids[b])]))
            r = radius[own[a : b + 1]]
            radii.append(float(r[0]) if np.all(r == r[0]) else r.tolist())
            points.append(pts[ids[a + 1 : b]])
    return VesselNetwork(np.array(nodes), edges, radii, points, tag=tag, where=where)


def save_vtk(network: VesselNetwork, path: str | os.PathLike, radius_array: str = RADIUS_ARRAY) -> Path:
    """Write ``network``'s centrelines as VTK polydata (``.vtp`` XML or legacy ``.vtk``) as VMTK
    writes split branches: one polyline per edge with its own copy of its end nodes, so that each
    edge keeps its radius there, in the point array ``radius_array``."""
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.vtkIOLegacy import vtkPolyDataWriter
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

    path = Path(path)
    coords = [network.centreline(e) for e in range(len(network.edges))]
    lines, first = vtkCellArray(), 0
    for verts in coords:
        lines.InsertNextCell(len(verts), list(range(first, first + len(verts))))
        first += len(verts)
    radius = np.concatenate(network.edge_radii)
    points = vtkPoints()
    points.SetData(numpy_to_vtk(np.concatenate(coords).astype(np.float64), deep=True))
    poly = vtkPolyData()
    poly.SetPoints(points)
    poly.SetLines(lines)
    array = numpy_to_vtk(radius.astype(np.float64), deep=True)
    array.SetName(radius_array)
    poly.GetPointData().AddArray(array)
    writer = vtkXMLPolyDataWriter() if path.suffix.lower() == ".vtp" else vtkPolyDataWriter()
    if isinstance(writer, vtkPolyDataWriter):
        writer.SetFileTypeToBinary()
    writer.SetFileName(str(path))
    writer.SetInputData(poly)
    path.parent.mkdir(parents=True, exist_ok=True)
    if writer.Write() != 1:
        raise OSError(f"vtk could not write {path}")
    return path


def load_network(path: str | os.PathLike, scale: float = 1.0, radius_array: str = RADIUS_ARRAY) -> VesselNetwork:
    """A network from a centreline file: ``.json`` (:data:`JSON_SCHEMA`, lengths in a) or VTK
    polydata ``.vtp`` / ``.vtk`` (lines and the point array ``radius_array``; ``scale`` a per
    file unit, e.g. 2000 for millimetres). VMTK users: give the merged centrelines
    (``vmtkcenterlinemerge``), whose branches meet at shared end points.

    :raises NetworkError: naming the file, if it is missing, unreadable or not a valid network
    """
    path = Path(path)
    check_range("world.network.scale", scale, 0.0, low_inclusive=False)
    if not path.is_file():
        raise NetworkError(f"network file {path} does not exist")
    suffix = path.suffix.lower()
    if suffix == ".json":
        return _load_json(path)
    if suffix in (".vtp", ".vtk"):
        return _load_vtk(path, scale, radius_array)
    raise NetworkError(f"network file {path}: unknown format {suffix!r}; known: .json, .vtp, .vtk")


# --- configs ------------------------------------------------------------------------------------


def network_vessel(
    file: str | None = None, scale: float = 1.0, radius_array: str = RADIUS_ARRAY, **tree: Any
) -> VesselNetwork:
    """The vessel of ``world.network``: the file ``file`` (relative paths from the repository
    root) if set, else :func:`bifurcating_tree` with the generator keys ``tree``."""
    if file is not None:
        return load_network(resolve_repo_path(file), scale, radius_array)
    if tree.get("lengths") is not None:
        tree["lengths"] = tuple(tree["lengths"])
    return bifurcating_tree(**tree)


def network_world(
    network: Mapping[str, Any],
    rbc_fraction: float = 0.0,
    seed: int = 0,
    grid_fine: float = 0.5,
    placement_voxel: float = 0.4,
    placement: str = "sequential",
) -> WorldSpec:
    """The world spec of ``conf/world/network.yaml``: a :class:`WorldSpec` whose vessel is
    :func:`network_vessel` of the ``world.network`` keys (``placement``: ``packed`` for the
    fractions sequential placement cannot reach, :data:`~microbot_rl.world.spec.PLACEMENTS`);
    ``placement`` and ``rbc_fraction`` are checked before the network is built."""
    check_placement(placement, rbc_fraction)
    return WorldSpec(network_vessel(**dict(network)), rbc_fraction, seed, grid_fine, placement_voxel, placement)
