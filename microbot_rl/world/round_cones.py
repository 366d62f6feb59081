"""Compiled geometry of a vessel network: a union of round cones, read from one flat vector.

The shape itself is documented in :mod:`microbot_rl.world.network`; this leaf module holds the
numba kernels that :func:`microbot_rl.world.vessel.lumen_outside` calls for the ``NETWORK``
kind, so that the simulator, the sensor, the scene grids and placement read a network exactly
as they read a straight tube: through one kind code and one parameter vector.

Layout of the parameter vector ``vp`` (float64; integers are stored exactly as floats):

- ``vp[0:HEADER]``: number of pieces ``S``; grid origin (3); inverse cell edge; grid dims (3);
  listing margin ``M`` (a); offsets of the piece block, the cell starts and the cell items;
- the piece block, ``PIECE`` floats per piece: start ``A`` (3), unit axis ``u`` (3), length
  ``L``, radii ``r_A, r_B``, ``sin(alpha) = (r_A - r_B) / L`` and ``cos(alpha)`` (0 when one end
  ball holds the other), the number of end planes (0-2), then two planes as (unit normal,
  offset): a point is on the lumen side of a plane when ``n . x - offset >= end_pad``;
- a uniform grid over the lumen's box grown by ``M`` plus one cell: ``cell_start``
  (``prod(dims) + 1``) and ``cell_items``, the pieces whose round cone comes within ``M`` of
  the cell (tested at the cell centre with the half diagonal added: the signed distance is
  1-Lipschitz). A query with ``wall_pad >= -M`` only tests its cell's pieces; one with a
  larger negative pad tests every piece, so both answers are exact.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Floats in the header and per piece.
HEADER, PIECE = 12, 20
#: Margin (a) by which a piece's bounding capsules must hold a point, or miss it, to decide it
#: without the exact distance; the rounding of the distances is below 1e-10 a for coordinates
#: up to 1e5 a.
MARGIN = 1e-6
_N, _ORIGIN, _INV, _DIMS, _MARGIN, _PIECES, _START, _ITEMS = 0, 1, 4, 5, 8, 9, 10, 11


@njit(cache=True, _nrt=False)
def cone_distance(vp: np.ndarray, o: int, x: float, y: float, z: float) -> float:
    """Exact signed distance (a) from ``(x, y, z)`` to the round cone of the piece at ``vp[o:]``:
    the convex hull of the balls ``(A, r_A)`` and ``(B, r_B)``, negative inside."""
    dx, dy, dz = x - vp[o], y - vp[o + 1], z - vp[o + 2]
    h = dx * vp[o + 3] + dy * vp[o + 4] + dz * vp[o + 5]
    d2 = dx * dx + dy * dy + dz * dz
    q = math.sqrt(max(d2 - h * h, 0.0))
    length, ra, rb, sa, ca = vp[o + 6], vp[o + 7], vp[o + 8], vp[o + 9], vp[o + 10]
    if ca == 0.0:  # one end ball holds the other
        if sa > 0.0:
            return math.sqrt(d2) - ra
        return math.sqrt((h - length) ** 2 + q * q) - rb
    s = h * ca - q * sa  # position along the tangent line of the (h, q) half-plane
    if s < 0.0:
        return math.sqrt(d2) - ra
    if s > length * ca:
        return math.sqrt((h - length) ** 2 + q * q) - rb
    return h * sa + q * ca - ra


@njit(cache=True, _nrt=False)
def segment_distance2(vp: np.ndarray, o: int, x: float, y: float, z: float) -> float:
    """Squared distance (a^2) from the point to the axis segment ``A``-``B`` of the piece at ``vp[o:]``."""
    dx, dy, dz = x - vp[o], y - vp[o + 1], z - vp[o + 2]
    t = min(max(dx * vp[o + 3] + dy * vp[o + 4] + dz * vp[o + 5], 0.0), vp[o + 6])
    ex, ey, ez = dx - t * vp[o + 3], dy - t * vp[o + 4], dz - t * vp[o + 5]
    return ex * ex + ey * ey + ez * ez


@njit(cache=True, _nrt=False)
def piece_contains(vp: np.ndarray, o: int, x: float, y: float, z: float, wall_pad: float, end_pad: float) -> bool:
    """Whether the piece at ``vp[o:]`` holds the point with ``wall_pad`` to its round cone's
    surface and ``end_pad`` to each of its end planes. The round cone lies between the capsules
    of its smaller and larger radius about the axis segment, so a point more than
    :data:`MARGIN` inside the smaller (padded) capsule or outside the larger is decided by them,
    the rest by the exact :func:`cone_distance`."""
    d2 = segment_distance2(vp, o, x, y, z)
    r_out = max(vp[o + 7], vp[o + 8]) - wall_pad + MARGIN
    if r_out < 0.0 or d2 > r_out * r_out:
        return False
    r_in = min(vp[o + 7], vp[o + 8]) - wall_pad - MARGIN
    if not (r_in > 0.0 and d2 < r_in * r_in) and cone_distance(vp, o, x, y, z) > -wall_pad:
        return False
    for k in range(int(vp[o + 11])):
        p = o + 12 + 4 * k
        if vp[p] * x + vp[p + 1] * y + vp[p + 2] * z - vp[p + 3] < end_pad:
            return False
    return True


@njit(cache=True, _nrt=False)
def grid_cell(vp: np.ndarray, g: int, x: float, y: float, z: float) -> int:
    """Flat index of the grid cell holding the point in the vector packed at ``vp[g:]``
    (:func:`pack`), -1 outside the grid (or NaN)."""
    inv = vp[g + _INV]
    fx = (x - vp[g + _ORIGIN]) * inv
    fy = (y - vp[g + _ORIGIN + 1]) * inv
    fz = (z - vp[g + _ORIGIN + 2]) * inv
    nx, ny, nz = vp[g + _DIMS], vp[g + _DIMS + 1], vp[g + _DIMS + 2]
    if not (0.0 <= fx < nx and 0.0 <= fy < ny and 0.0 <= fz < nz):
        return -1
    return (int(fx) * int(ny) + int(fy)) * int(nz) + int(fz)


@njit(cache=True, _nrt=False)
def grid_pieces(vp: np.ndarray, g: int, c: int) -> tuple[int, int, int]:
    """``(items, first, end)`` of cell ``c`` of the vector packed at ``vp[g:]``: the cell lists
    the pieces ``int(vp[items + k])`` for ``k`` in ``range(first, end)``, in increasing order."""
    start = g + int(vp[g + _START])
    return g + int(vp[g + _ITEMS]), int(vp[start + c]), int(vp[start + c + 1])


@njit(cache=True, _nrt=False)
def _cell(vp: np.ndarray, x: float, y: float, z: float) -> int:
    """Flat index of the grid cell holding the point, -1 outside the grid (or NaN)."""
    return grid_cell(vp, 0, x, y, z)


@njit(cache=True, _nrt=False)
def piece_count(vp: np.ndarray) -> int:
    """Number of pieces in the parameter vector."""
    return int(vp[_N])


@njit(cache=True, _nrt=False)
def piece_offset(vp: np.ndarray, i: int) -> int:
    """Offset of piece ``i``'s block in the parameter vector (the ``o`` of :func:`piece_contains`)."""
    return int(vp[_PIECES]) + PIECE * i


@njit(cache=True, _nrt=False)
def network_outside(vp: np.ndarray, x: float, y: float, z: float, wall_pad: float, end_pad: float) -> bool:
    """True unless some piece holds the point with ``wall_pad`` and ``end_pad``
    (:func:`piece_contains`)."""
    pieces = int(vp[_PIECES])
    if wall_pad < -vp[_MARGIN]:
        for i in range(int(vp[_N])):
            if piece_contains(vp, pieces + PIECE * i, x, y, z, wall_pad, end_pad):
                return False
        return True
    c = _cell(vp, x, y, z)
    if c < 0:
        return True
    start, items = int(vp[_START]), int(vp[_ITEMS])
    for k in range(int(vp[start + c]), int(vp[start + c + 1])):
        if piece_contains(vp, pieces + PIECE * int(vp[items + k]), x, y, z, wall_pad, end_pad):
            return False
    return True


@njit(cache=True, _nrt=False)
def network_depth(vp: np.ndarray, x: float, y: float, z: float) -> float:
    """``max`` over pieces of ``min(-signed distance, distances past its end planes)`` (a): positive
    inside the lumen, 1-Lipschitz, the distance to the wall away from junction creases; ``-M``
    where no piece comes within the margin."""
    best = -vp[_MARGIN]
    c = _cell(vp, x, y, z)
    if c < 0:
        return best
    pieces, start, items = int(vp[_PIECES]), int(vp[_START]), int(vp[_ITEMS])
    for k in range(int(vp[start + c]), int(vp[start + c + 1])):
        o = pieces + PIECE * int(vp[items + k])
        g = -cone_distance(vp, o, x, y, z)
        for j in range(int(vp[o + 11])):
            p = o + 12 + 4 * j
            g = min(g, vp[p] * x + vp[p + 1] * y + vp[p + 2] * z - vp[p + 3])
        best = max(best, g)
    return best


@njit(cache=True, _nrt=False)
def cross_radius(vp: np.ndarray, o: int, h: float) -> float:
    """Radius (a) of the piece's round cone in the cross-section at axial coordinate ``h``
    (distance along ``u`` from ``A``): the lateral surface ``(r_A - h sin) / cos`` between the
    tangent circles, the end balls' caps beyond them, 0 past the caps."""
    length, ra, rb, sa, ca = vp[o + 6], vp[o + 7], vp[o + 8], vp[o + 9], vp[o + 10]
    if ca == 0.0:
        if sa > 0.0:
            return math.sqrt(max(ra * ra - h * h, 0.0))
        return math.sqrt(max(rb * rb - (h - length) ** 2, 0.0))
    if h < ra * sa:
        return math.sqrt(max(ra * ra - h * h, 0.0))
    if h > length + rb * sa:
        return math.sqrt(max(rb * rb - (h - length) ** 2, 0.0))
    return (ra - h * sa) / ca


@njit(cache=True, _nrt=False)
def locate_one(vp: np.ndarray, x: float, y: float, z: float) -> tuple[int, float, float, float, float, float]:
    """``(piece, t, rx, ry, rz, radius)`` of one point: of the pieces holding it (no padding),
    the one with the smallest ``q / Q(h)`` (radial distance from its axis over its cross-section
    radius :func:`cross_radius` there; ties to the lower index); ``t = clamp(h / L, 0, 1)``,
    ``(rx, ry, rz)`` the point's offset perpendicular to that axis and ``radius = Q(h)``;
    ``(-1, 0, 0, 0, 0, 0)`` outside the lumen."""
    best, best_norm = -1, math.inf
    bt, brx, bry, brz, brad = 0.0, 0.0, 0.0, 0.0, 0.0
    c = _cell(vp, x, y, z)
    if c < 0:
        return best, bt, brx, bry, brz, brad
    pieces, start, items = int(vp[_PIECES]), int(vp[_START]), int(vp[_ITEMS])
    for k in range(int(vp[start + c]), int(vp[start + c + 1])):
        i = int(vp[items + k])
        o = pieces + PIECE * i
        if not piece_contains(vp, o, x, y, z, 0.0, 0.0):
            continue
        dx, dy, dz = x - vp[o], y - vp[o + 1], z - vp[o + 2]
        ux, uy, uz = vp[o + 3], vp[o + 4], vp[o + 5]
        h = dx * ux + dy * uy + dz * uz
        rx, ry, rz = dx - h * ux, dy - h * uy, dz - h * uz
        radius = cross_radius(vp, o, h)
        if radius <= 0.0:
            continue
        norm = math.sqrt(rx * rx + ry * ry + rz * rz) / radius
        if norm < best_norm or (norm == best_norm and i < best):
            best, best_norm = i, norm
            bt = min(1.0, max(0.0, h / vp[o + 6]))
            brx, bry, brz, brad = rx, ry, rz, radius
    return best, bt, brx, bry, brz, brad


@njit(cache=True)
def _list_pieces(flat, n, origin, cell, dims, reach, count_only, start, items):
    """Visit every (cell, piece) pair whose cone comes within ``reach`` of the cell centre
    (reach = margin + half diagonal): count them into ``start[c + 1]`` or fill ``items``."""
    fill = start.copy()
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    for i in range(n):
        o = PIECE * i
        for d in range(3):
            a, b = flat[o + d], flat[o + d] + flat[o + 6] * flat[o + 3 + d]
            r = max(flat[o + 7], flat[o + 8]) + reach
            lo[d] = max(0, int(math.floor((min(a, b) - r - origin[d]) / cell)))
            hi[d] = min(dims[d] - 1, int(math.floor((max(a, b) + r - origin[d]) / cell)))
        for ix in range(lo[0], hi[0] + 1):
            x = origin[0] + (ix + 0.5) * cell
            for iy in range(lo[1], hi[1] + 1):
                y = origin[1] + (iy + 0.5) * cell
                for iz in range(lo[2], hi[2] + 1):
                    z = origin[2] + (iz + 0.5) * cell
                    if cone_distance(flat, o, x, y, z) >= reach:
                        continue
                    c = (ix * dims[1] + iy) * dims[2] + iz
                    if count_only:
                        start[c + 1] += 1
                    else:
                        items[fill[c]] = i
                        fill[c] += 1


def pack(pieces: np.ndarray, low: np.ndarray, high: np.ndarray, margin: float = 4.0, max_cells: int = 200_000) -> np.ndarray:
    """The parameter vector of a network from its piece rows ``(S, PIECE)`` and the lumen's box
    ``[low, high]``: the grid's cell edge is the smallest of at least 2 a that keeps it within
    ``max_cells`` cells."""
    pieces = np.ascontiguousarray(pieces, dtype=np.float64)
    n = pieces.shape[0]
    low = np.asarray(low, dtype=np.float64) - margin
    high = np.asarray(high, dtype=np.float64) + margin
    cell = max(2.0, float(np.prod(high - low) / max_cells) ** (1 / 3))
    origin = low - cell
    dims = np.ceil((high + cell - origin) / cell).astype(np.int64)
    reach = margin + 0.5 * math.sqrt(3.0) * cell
    flat = pieces.ravel()
    start = np.zeros(int(np.prod(dims)) + 1, dtype=np.int64)
    _list_pieces(flat, n, origin, cell, dims, reach, True, start, np.zeros(0, np.int64))
    start = np.cumsum(start)
    items = np.empty(int(start[-1]), dtype=np.int64)
    _list_pieces(flat, n, origin, cell, dims, reach, False, start, items)
    header = np.zeros(HEADER)
    header[_N] = n
    header[_ORIGIN : _ORIGIN + 3] = origin
    header[_INV] = 1.0 / cell
    header[_DIMS : _DIMS + 3] = dims
    header[_MARGIN] = margin
    header[_PIECES] = HEADER
    header[_START] = HEADER + flat.size
    header[_ITEMS] = HEADER + flat.size + start.size
    return np.concatenate([header, flat, start.astype(np.float64), items.astype(np.float64)])
