"""Blood flow: Hagen-Poiseuille through a vessel network, and the velocity fields robots and RBCs feel.

Units. Lengths in ``a``, time in ``tau``, velocities in ``a/tau`` (configs quote flow speeds in
units of ``v_sp``). Pressures are reduced by the plasma viscosity ``mu``: a pressure ``P`` here
is ``P_phys / mu`` in ``1/tau``, so the Hagen-Poiseuille law of a segment of radius ``R`` and
length ``L`` reads ``Q = pi R^4 (P_i - P_j) / (8 L)`` (``a^3/tau``): ``mu`` cancels from every
flow and speed and never needs a value.

Network (:func:`solve_network`). Each edge is a straight-or-curved tube of resistance
``8 mu L / (pi R^4)``; mass is conserved at every node that is neither an inlet nor an outlet
(Kirchhoff), outlets are held at a given pressure (0 by default) and inlets either inject a given
volume flow or are held at a given pressure. The node pressures solve one sparse symmetric
linear system (the graph Laplacian weighted by the conductances, Dirichlet rows removed).

Fields. Every field answers :meth:`VelocityField.velocity` and :meth:`VelocityField.vorticity`
for arrays of points, through the one compiled :func:`flow_at` the simulator's kernel also calls
(a field only carries a kind code and a parameter vector, as vessels do):

- :class:`UniformFlow`: ``u = v_flow`` everywhere, ``omega = 0`` (the paper's flow, Eq. 6);
- :class:`PoiseuilleTube`: in the straight vessel (axis ``z``, radius ``R``),
  ``u = 2 U (1 - r^2/R^2) e_z`` for ``r < R`` (any ``z``), zero beyond; its vorticity is
  ``omega = (4 U / R^2) (-y, x, 0)``, ``|omega| = 4 U r / R^2``;
- :class:`NetworkFlow`: the Poiseuille profile along each straight piece of a network. A point
  belongs to the piece in whose tube it lies deepest: for each piece (axis from ``A`` to ``B``,
  radius ``R0`` at ``A`` to ``R1`` at ``B``) take ``t = clamp((x - A).(B - A) / |B - A|^2, 0, 1)``,
  the foot ``F = A + t (B - A)``, the radial vector ``rho = x - F`` and the local radius
  ``R = R0 + t (R1 - R0)``; the piece of least ``|rho|^2 / R^2`` wins (the first on a tie). With
  the piece's edge flow ``Q`` (signed along the piece) the local mean speed is
  ``U = Q / (pi R^2)`` (mass conserved along a tapering piece) and
  ``u = 2 U (1 - |rho|^2/R^2) e``, ``e = (B - A)/|B - A|``, ``omega = -(4 U / R^2) rho x e``; zero
  where ``|rho| >= R`` for every piece. This is the junction blend: inside a junction each point
  takes the profile of the piece it is deepest in, so the field is continuous within a piece
  (including the half-ball caps past its ends, where ``t`` is clamped and ``rho`` is the distance
  to the end point) and jumps where the winning piece changes. The taper's radial velocity and
  the axial change of ``U`` are left out of ``u`` and ``omega`` (exact for a constant radius).
  *Lookup*: a piece scores below 1 only inside its capsule (radius ``max(R0, R1)`` about the
  axis segment), so a uniform grid built once per field lists, per cell, the pieces whose
  capsule comes within :data:`GRID_MARGIN` of it, and a point scores only its cell's pieces, in
  increasing order with the same tie rule: the winner is the full scan's
  (:func:`locate_piece_scan`), bit for bit.

A sphere in the flow is advected by ``u`` and turns with half the vorticity,
``dp/dt = (1/2) omega x p`` (Zöttl & Stark, PRL 108, 218104, 2012); :func:`advance
<microbot_rl.world.robot.advance>` integrates both.
"""

from __future__ import annotations

import copy
import math
from abc import ABC
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import spsolve

from microbot_rl.errors import ConfigError, check_range
from microbot_rl.world.round_cones import PIECE, grid_cell, grid_pieces, pack
from microbot_rl.world.vessel import StraightVessel

UNIFORM, TUBE, NETWORK = 0, 1, 2

#: Values per piece in a :class:`NetworkFlow` parameter vector: A (3), B - A (3),
#: 1 / |B - A|^2, R0, R1, Q, 1 / |B - A|. The pieces follow the count; the lookup grid
#: (:func:`lookup_grid`) follows the pieces.
PIECE_WIDTH = 11


#: Margin (a) by which the lookup grid grows each piece's capsule: far above the rounding of a
#: score, so a piece the grid leaves out of a cell scores at least 1 everywhere in it.
GRID_MARGIN = 1e-3


@njit(cache=True, _nrt=False)
def _piece_score(fp: np.ndarray, s: int, x: float, y: float, z: float):
    """``(|rho|^2 / R^2, t, rho_x, rho_y, rho_z, R)`` of the point for piece ``s`` (module doc)."""
    o = 1 + s * PIECE_WIDTH
    dx, dy, dz = x - fp[o], y - fp[o + 1], z - fp[o + 2]
    ex, ey, ez = fp[o + 3], fp[o + 4], fp[o + 5]
    t = min(1.0, max(0.0, (dx * ex + dy * ey + dz * ez) * fp[o + 6]))
    rx, ry, rz = dx - t * ex, dy - t * ey, dz - t * ez
    radius = fp[o + 7] + t * (fp[o + 8] - fp[o + 7])
    return (rx * rx + ry * ry + rz * rz) / (radius * radius), t, rx, ry, rz, radius


@njit(cache=True, _nrt=False)
def locate_piece(fp: np.ndarray, x: float, y: float, z: float):
    """The piece a point belongs to in a packed network (module doc): ``(piece or -1, t, rho_x,
    rho_y, rho_z, R)``; -1 where the point lies in no piece's tube. Only the pieces the lookup
    grid lists for the point's cell are scored, in increasing order as in :func:`locate_piece_scan`,
    so the answer is the full scan's bit for bit."""
    g = 1 + int(fp[0]) * PIECE_WIDTH
    best, best_score = -1, 1.0
    bt, brx, bry, brz, br = 0.0, 0.0, 0.0, 0.0, 0.0
    c = grid_cell(fp, g, x, y, z)
    if c < 0:
        return best, bt, brx, bry, brz, br
    items, first, end = grid_pieces(fp, g, c)
    for k in range(first, end):
        s = int(fp[items + k])
        score, t, rx, ry, rz, radius = _piece_score(fp, s, x, y, z)
        if score < best_score:
            best, best_score = s, score
            bt, brx, bry, brz, br = t, rx, ry, rz, radius
    return best, bt, brx, bry, brz, br


@njit(cache=True, _nrt=False)
def locate_piece_scan(fp: np.ndarray, x: float, y: float, z: float):
    """:func:`locate_piece` by scoring every piece (the reference the grid is tested against)."""
    best, best_score = -1, 1.0
    bt, brx, bry, brz, br = 0.0, 0.0, 0.0, 0.0, 0.0
    for s in range(int(fp[0])):
        score, t, rx, ry, rz, radius = _piece_score(fp, s, x, y, z)
        if score < best_score:
            best, best_score = s, score
            bt, brx, bry, brz, br = t, rx, ry, rz, radius
    return best, bt, brx, bry, brz, br


def lookup_grid(pieces: np.ndarray, piece_radius: np.ndarray) -> np.ndarray:
    """The lookup grid of :func:`locate_piece` (packed by :func:`~microbot_rl.world.round_cones.pack`):
    per cell, the pieces whose capsule (radius ``max(R0, R1)`` about the axis segment, holding the
    piece's tube) comes within :data:`GRID_MARGIN` of the cell."""
    a, b = pieces[:, 0], pieces[:, 1]
    length = np.linalg.norm(b - a, axis=1)
    r_max = piece_radius.max(axis=1)
    rows = np.zeros((len(pieces), PIECE))
    rows[:, 0:3], rows[:, 3:6], rows[:, 6] = a, (b - a) / length[:, None], length
    rows[:, 7] = rows[:, 8] = r_max
    rows[:, 10] = 1.0  # cos(alpha): a capsule is a round cone of equal radii
    low = (np.minimum(a, b) - r_max[:, None]).min(axis=0)
    high = (np.maximum(a, b) + r_max[:, None]).max(axis=0)
    return pack(rows, low, high, margin=GRID_MARGIN)


@njit(cache=True, _nrt=False)
def flow_at(kind: int, fp: np.ndarray, x: float, y: float, z: float):
    """Velocity ``(ux, uy, uz)`` (a/tau) and vorticity ``(wx, wy, wz)`` (1/tau) of the field
    ``(kind, fp)`` at one point: the one implementation every field and kernel uses."""
    if kind == UNIFORM:
        return fp[0], fp[1], fp[2], 0.0, 0.0, 0.0
    if kind == TUBE:
        mean, radius = fp[0], fp[1]
        r2 = (x * x + y * y) / (radius * radius)
        if r2 >= 1.0:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        g = 4.0 * mean / (radius * radius)
        return 0.0, 0.0, 2.0 * mean * (1.0 - r2), -g * y, g * x, 0.0
    s, _, rx, ry, rz, radius = locate_piece(fp, x, y, z)
    if s < 0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    o = 1 + s * PIECE_WIDTH
    inv_len = fp[o + 10]
    ex, ey, ez = fp[o + 3] * inv_len, fp[o + 4] * inv_len, fp[o + 5] * inv_len
    r2 = radius * radius
    mean = fp[o + 9] / (math.pi * r2)
    w = 2.0 * mean * (1.0 - (rx * rx + ry * ry + rz * rz) / r2)
    g = -4.0 * mean / r2  # omega = g rho x e
    return w * ex, w * ey, w * ez, g * (ry * ez - rz * ey), g * (rz * ex - rx * ez), g * (rx * ey - ry * ex)


@njit(cache=True)
def _flow_many(kind, fp, pts, vel, vort):
    for i in range(pts.shape[0]):
        vel[i, 0], vel[i, 1], vel[i, 2], vort[i, 0], vort[i, 1], vort[i, 2] = flow_at(
            kind, fp, pts[i, 0], pts[i, 1], pts[i, 2]
        )


class VelocityField(ABC):
    """A steady flow: velocity and vorticity at any point (lengths in a, time in tau).

    Subclasses set :attr:`kind` and :attr:`params`, read by the compiled :func:`flow_at`.
    """

    kind: ClassVar[int]
    params: np.ndarray

    def _evaluate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
        vel, vort = np.empty_like(pts), np.empty_like(pts)
        _flow_many(self.kind, self.params, pts, vel, vort)
        shape = np.shape(points)
        return vel.reshape(shape), vort.reshape(shape)

    def velocity(self, points: np.ndarray) -> np.ndarray:
        """Flow velocity (a/tau) at ``points`` (shape ``(..., 3)``)."""
        return self._evaluate(points)[0]

    def vorticity(self, points: np.ndarray) -> np.ndarray:
        """Vorticity ``curl u`` (1/tau) at ``points``; a sphere turns at half of it."""
        return self._evaluate(points)[1]

    @property
    def uniform(self) -> bool:
        """True for the uniform flow, which the kernel integrates exactly as before (no turning)."""
        return self.kind == UNIFORM

    #: Indices of :attr:`params` that scale with the flow (the rest is geometry).
    _speed_params: ClassVar[slice | np.ndarray] = slice(None)

    def scaled(self, factor: float) -> VelocityField:
        """The same field with every velocity and vorticity times ``factor >= 0``: Stokes flow is
        linear in its drive, so this is the vessel at ``factor`` times its inlet flow (or
        pressure differences)."""
        factor = check_range("VelocityField.scaled: factor", factor, 0.0, argument=True)
        field = copy.copy(self)
        field.params = self.params.copy()
        field.params[self._speed_params] *= factor
        return field


class UniformFlow(VelocityField):
    """The same velocity everywhere (the paper's external flow, ``physics.flow``), no vorticity.

    :param velocity: the flow velocity (a/tau), lab frame
    """

    kind = UNIFORM

    def __init__(self, velocity: tuple[float, float, float] | np.ndarray = (0.0, 0.0, 0.0)) -> None:
        self.params = np.ascontiguousarray(np.asarray(velocity, dtype=np.float64).reshape(3))


class PoiseuilleTube(VelocityField):
    """Poiseuille flow in the straight vessel: ``u = 2 U (1 - r^2/R^2) e_z`` (module doc).

    :param mean_speed: ``U``, the mean over the cross-section (a/tau); ``u_max = 2 U`` on the axis
    :param radius: ``R``, the lumen radius (a)
    """

    kind = TUBE
    _speed_params = slice(0, 1)

    def __init__(self, mean_speed: float, radius: float) -> None:
        mean_speed = check_range("PoiseuilleTube: mean_speed", mean_speed, argument=True)
        self.radius = check_range("PoiseuilleTube: radius", radius, 0.0, low_inclusive=False, argument=True)
        self.params = np.array([mean_speed, self.radius])

    @property
    def mean_speed(self) -> float:
        """``U`` (a/tau)."""
        return float(self.params[0])


class NetworkFlow(VelocityField):
    """The Poiseuille profile along every piece of a vessel network (module doc).

    :param network: a network with ``pieces (S, 2, 3)``, ``piece_edge (S,)`` and
        ``piece_radius (S, 2)``; each piece is taken to run in its edge's direction, from
        ``edges[e, 0]`` towards ``edges[e, 1]``
    :param edge_flow: ``(E,)`` volume flow of each edge (a^3/tau), positive from ``edges[e, 0]``
        to ``edges[e, 1]`` (:attr:`NetworkSolution.flow`)
    """

    kind = NETWORK

    def __init__(self, network: Any, edge_flow: np.ndarray) -> None:
        pieces = np.asarray(network.pieces, dtype=np.float64).reshape(-1, 2, 3)
        piece_edge = np.asarray(network.piece_edge, dtype=np.int64).reshape(-1)
        piece_radius = np.asarray(network.piece_radius, dtype=np.float64).reshape(-1, 2)
        self.edge_flow = np.asarray(edge_flow, dtype=np.float64).reshape(-1)
        if not (len(pieces) == len(piece_edge) == len(piece_radius)):
            raise ValueError("NetworkFlow: pieces, piece_edge and piece_radius must have the same length")
        if len(piece_edge) and (piece_edge.min() < 0 or piece_edge.max() >= len(self.edge_flow)):
            raise ValueError(f"NetworkFlow: piece_edge must index the {len(self.edge_flow)} edges of edge_flow")
        d = pieces[:, 1] - pieces[:, 0]
        length = np.linalg.norm(d, axis=1)
        if np.any(length <= 0) or np.any(piece_radius <= 0):
            raise ValueError("NetworkFlow: every piece needs a positive length and positive radii")
        packed = np.column_stack([pieces[:, 0], d, 1.0 / length**2, piece_radius, self.edge_flow[piece_edge], 1.0 / length])
        self.params = np.concatenate([[float(len(pieces))], packed.ravel(), lookup_grid(pieces, piece_radius)])
        self._speed_params = 1 + 9 + PIECE_WIDTH * np.arange(len(pieces))  # each piece's Q

    def scaled(self, factor: float) -> NetworkFlow:
        field = super().scaled(factor)
        field.edge_flow = self.edge_flow * factor
        return field

    def locate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The piece each point takes its profile from (module doc): ``(piece or -1 (N,), t (N,),
        radial vector from the axis (N, 3), local radius (N,))``."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
        out = np.empty((len(pts), 6))
        _locate_many(self.params, pts, out)
        return out[:, 0].astype(np.int64), out[:, 1], out[:, 2:5], out[:, 5]


@njit(cache=True)
def _locate_many(fp, pts, out):
    for i in range(pts.shape[0]):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3], out[i, 4], out[i, 5] = locate_piece(fp, pts[i, 0], pts[i, 1], pts[i, 2])


class NetworkSolution(NamedTuple):
    """Hagen-Poiseuille flow through a network (units: module doc).

    :ivar pressure: ``(N,)`` node pressures ``P / mu`` (1/tau)
    :ivar flow: ``(E,)`` volume flow per edge (a^3/tau), positive from ``edges[e, 0]`` to
        ``edges[e, 1]``
    :ivar mean_speed: ``(E,)`` mean speed ``U = Q / (pi R^2)`` per edge (a/tau), same sign
    """

    pressure: np.ndarray
    flow: np.ndarray
    mean_speed: np.ndarray


def conductance(radius: np.ndarray, length: np.ndarray) -> np.ndarray:
    """Hagen-Poiseuille conductance ``pi R^4 / (8 L)`` of tubes (a^3, times ``1/mu``): the
    inverse of the resistance ``8 mu L / (pi R^4)``."""
    return math.pi * np.asarray(radius, dtype=np.float64) ** 4 / (8.0 * np.asarray(length, dtype=np.float64))


def solve_network(
    nodes: np.ndarray,
    edges: np.ndarray,
    radius: np.ndarray,
    length: np.ndarray,
    inlets: np.ndarray,
    outlets: np.ndarray,
    inlet_flow: np.ndarray | float | None = None,
    inlet_pressure: np.ndarray | float | None = None,
    outlet_pressure: np.ndarray | float = 0.0,
) -> NetworkSolution:
    """Hagen-Poiseuille flow through a graph, as one sparse linear system (module doc).

    :param nodes: ``(N, 3)`` node positions (a); only their number is used
    :param edges: ``(E, 2)`` node indices of each edge
    :param radius, length: ``(E,)`` edge radii and centreline lengths (a)
    :param inlets, outlets: node indices
    :param inlet_flow: volume flow into the network at each inlet (a^3/tau), or
    :param inlet_pressure: pressure ``P / mu`` held at each inlet (1/tau): give exactly one
    :param outlet_pressure: pressure held at each outlet (1/tau)
    """
    n = len(np.asarray(nodes))
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    radius = np.asarray(radius, dtype=np.float64).reshape(-1)
    length = np.asarray(length, dtype=np.float64).reshape(-1)
    inlets = np.asarray(inlets, dtype=np.int64).reshape(-1)
    outlets = np.asarray(outlets, dtype=np.int64).reshape(-1)
    _check_graph(n, edges, radius, length, inlets, outlets)
    if (inlet_flow is None) == (inlet_pressure is None):
        raise ConfigError("world.flow.drive", None, "an inlet flow or an inlet pressure, exactly one")
    g = conductance(radius, length)
    rows = np.r_[np.arange(len(edges)), np.arange(len(edges))]
    signs = np.r_[np.ones(len(edges)), -np.ones(len(edges))]
    incidence = sp.csr_matrix((signs, (rows, np.r_[edges[:, 0], edges[:, 1]])), shape=(len(edges), n))
    laplacian = (incidence.T @ sp.diags(g) @ incidence).tocsr()  # (L P)_i: net flow out of node i
    pressure = np.zeros(n)
    source = np.zeros(n)
    fixed = np.zeros(n, dtype=bool)
    pressure[outlets] = _per_node("world.flow.outlet_pressure", outlet_pressure, len(outlets))
    fixed[outlets] = True
    if inlet_pressure is not None:
        pressure[inlets] = _per_node("world.flow.inlet_pressure", inlet_pressure, len(inlets))
        fixed[inlets] = True
    else:
        source[inlets] = _per_node("world.flow.mean_speed", inlet_flow, len(inlets))
    free = ~fixed
    if free.any():
        rhs = source[free] - laplacian[free][:, fixed] @ pressure[fixed]
        pressure[free] = np.atleast_1d(spsolve(laplacian[free][:, free].tocsc(), rhs))
    flow = g * (pressure[edges[:, 0]] - pressure[edges[:, 1]])
    return NetworkSolution(pressure, flow, flow / (math.pi * radius**2))


def _per_node(key: str, value: np.ndarray | float, n: int) -> np.ndarray:
    """``value`` broadcast to ``n`` nodes, all finite, else a :class:`ConfigError` naming ``key``."""
    v = np.broadcast_to(np.asarray(value, dtype=np.float64), (n,)) if np.ndim(value) == 0 else np.asarray(value, float)
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise ConfigError(key, value, f"one finite number, or one per node ({n})")
    return v


def _check_graph(n, edges, radius, length, inlets, outlets) -> None:
    """Refuse a graph the solver cannot solve, naming the network (``world.vessel``)."""
    if len(edges) == 0 or edges.min() < 0 or edges.max() >= n:
        raise ConfigError("world.vessel", f"edges {edges.tolist()}", f"at least one edge, node indices in [0, {n - 1}]")
    if np.any(edges[:, 0] == edges[:, 1]):
        raise ConfigError("world.vessel", f"edges {edges.tolist()}", "no edge from a node to itself")
    for name, values in (("edge radii", radius), ("edge lengths", length)):
        if values.shape != (len(edges),) or not np.all(values > 0) or not np.all(np.isfinite(values)):
            raise ConfigError("world.vessel", f"{name} {values.tolist()}", f"{len(edges)} positive numbers, one per edge")
    for name, ends in (("inlets", inlets), ("outlets", outlets)):
        if len(ends) == 0 or ends.min() < 0 or ends.max() >= n:
            raise ConfigError("world.vessel", f"{name} {ends.tolist()}", f"at least one node index in [0, {n - 1}]")
    if np.intersect1d(inlets, outlets).size:
        raise ConfigError("world.vessel", f"outlets {outlets.tolist()}", "no node that is also an inlet")
    adjacency = sp.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    _, label = connected_components(adjacency, directed=False)
    unanchored = np.setdiff1d(np.arange(n), np.flatnonzero(np.isin(label, label[outlets])))
    if unanchored.size:
        raise ConfigError("world.vessel", f"nodes {unanchored[:5].tolist()}", "every node connected to an outlet by edges")


#: Flow kinds of ``world.flow.kind``.
FLOW_KINDS = ("uniform", "poiseuille")


@dataclass(frozen=True)
class FlowParams:
    """``world.flow``: which flow the robots (and moving RBCs) are in.

    :param kind: ``uniform``: ``physics.flow`` everywhere (the paper's); ``poiseuille``:
        Hagen-Poiseuille flow of the vessel (the straight vessel's tube profile, or a network's
        solved flow)
    :param mean_speed: ``poiseuille``: the mean speed ``U`` of the straight vessel, or of each
        inlet vessel of a network driven by flow (units of ``v_sp``)
    :param drive: network only: ``flow`` (each inlet's ``mean_speed`` given) or ``pressure``
        (``inlet_pressure`` given)
    :param inlet_pressure: ``P / mu`` held at the inlets with ``drive: pressure`` (1/tau)
    :param outlet_pressure: ``P / mu`` held at the outlets (1/tau)
    """

    kind: str = "uniform"
    mean_speed: float = 0.0
    drive: str = "flow"
    inlet_pressure: float = 0.0
    outlet_pressure: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in FLOW_KINDS:
            raise ConfigError("world.flow.kind", self.kind, f"one of {list(FLOW_KINDS)}")
        check_range("world.flow.mean_speed", self.mean_speed, 0.0)
        if self.kind == "uniform" and self.mean_speed != 0.0:
            raise ConfigError(
                "world.flow.mean_speed", self.mean_speed, "0 with world.flow.kind = uniform (its flow is physics.flow)"
            )
        if self.drive not in ("flow", "pressure"):
            raise ConfigError("world.flow.drive", self.drive, "flow or pressure")
        check_range("world.flow.inlet_pressure", self.inlet_pressure)
        check_range("world.flow.outlet_pressure", self.outlet_pressure)

    def field(self, vessel: Any, uniform: tuple[float, float, float], v_sp: float) -> VelocityField:
        """The velocity field in ``vessel``; ``uniform`` is ``physics.flow`` (a/tau) and ``v_sp``
        the robot's speed (a/tau), the unit of ``mean_speed``."""
        if self.kind == "uniform":
            return UniformFlow(uniform)
        if any(v != 0.0 for v in uniform):
            raise ConfigError("physics.flow", list(uniform), f"[0, 0, 0] with world.flow.kind = {self.kind}")
        if hasattr(vessel, "pieces"):
            return NetworkFlow(vessel, self.solve(vessel, v_sp).flow)
        if isinstance(vessel, StraightVessel):
            return PoiseuilleTube(self.mean_speed * v_sp, vessel.radius)
        raise ConfigError(
            "world.flow.kind", self.kind, f"uniform in a {type(vessel).__name__} (poiseuille: straight vessels and networks)"
        )

    def solve(self, network: Any, v_sp: float) -> NetworkSolution:
        """Hagen-Poiseuille flow through ``network`` as configured (``drive``)."""
        inlets = np.asarray(network.inlets, dtype=np.int64).reshape(-1)
        edges = np.asarray(network.edges, dtype=np.int64)
        radius = np.asarray(network.edge_radius, dtype=np.float64)
        drive: dict[str, Any] = {"inlet_pressure": self.inlet_pressure}
        if self.drive == "flow":
            inlet_radius = np.array([radius[np.flatnonzero((edges == i).any(axis=1))[0]] for i in inlets])
            drive = {"inlet_flow": self.mean_speed * v_sp * math.pi * inlet_radius**2}
        return solve_network(
            network.nodes,
            edges,
            radius,
            network.edge_length,
            inlets,
            network.outlets,
            outlet_pressure=self.outlet_pressure,
            **drive,
        )


#: The paper's setting: only the uniform ``physics.flow``.
UNIFORM_FLOW = FlowParams()
