"""Red blood cell shape: the authors' fast biconcave approximation (SPEC, paper Fig. S2).

An RBC has centre ``c``, unit symmetry axis ``n`` and scale ``s`` (``s ~ U[1.5, 2.0]``; diameter
``8 s`` a = 6-8 µm). For a point ``d = x - c`` let ``h = |d . n|`` and ``rho`` its distance from
the axis. The RBC occupies ``rho < 4 s`` and ``h < 0.5 s + 0.2 rho``: thin at the centre (full
thickness ``s``) and thick at the rim (``2.6 s``). Padding by a robot radius (1 a) gives the
region a robot centre may not enter: ``rho < 4 s + 1`` and ``h - 0.5 s - 0.2 rho < 1``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.core import types
from numba.extending import overload

SCALE_MIN, SCALE_MAX = 1.5, 2.0
#: The shape, per unit of scale ``s``: the rim's radius (``rho < 4 s``), the half-thickness at
#: the centre (``h < 0.5 s`` at ``rho = 0``) and the surface's slope (``h = 0.5 s + 0.2 rho``).
RIM_RADIUS, CENTRE_HALF, RIM_SLOPE = 4.0, 0.5, 0.2
#: Half-height of the shape at its rim, ``1.3 s``: ``CENTRE_HALF + RIM_SLOPE * RIM_RADIUS``.
HALF_HEIGHT = CENTRE_HALF + RIM_SLOPE * RIM_RADIUS
#: The surface has slope :data:`RIM_SLOPE`, so ``h - 0.2 rho`` is sqrt(1 + 0.2^2)-Lipschitz:
#: padding ``h`` by this factor times ``d`` covers a ``d``-dilation.
H_PAD_FACTOR = math.sqrt(1.0 + RIM_SLOPE**2)
#: Exact volume of the shape, ``V = 4 pi (4 + 12.8 / 3) s^3`` (a^3); the SPEC's rounded
#: ``(4/3) pi (1.5 s)(4 s)^2 1.03 = 103.5 s^3`` is 0.3 % lower.
VOLUME_COEFF = 4.0 * math.pi * (4.0 + 12.8 / 3.0)


@njit(cache=True, _nrt=False)
def rbc_contains(rbcs: np.ndarray, j: int, x: float, y: float, z: float, pad_rho: float, pad_h: float) -> bool:
    """True if the point lies in RBC ``j`` padded by ``pad_rho`` radially and ``pad_h`` in ``h``.

    ``rbcs`` is the ``(M, 7)`` array of rows ``(centre, axis, scale)``.
    """
    dx = x - rbcs[j, 0]
    dy = y - rbcs[j, 1]
    dz = z - rbcs[j, 2]
    hs = dx * rbcs[j, 3] + dy * rbcs[j, 4] + dz * rbcs[j, 5]
    scale = rbcs[j, 6]
    rho2 = dx * dx + dy * dy + dz * dz - hs * hs
    rho = math.sqrt(rho2) if rho2 > 0.0 else 0.0
    return rho < RIM_RADIUS * scale + pad_rho and abs(hs) - CENTRE_HALF * scale - RIM_SLOPE * rho < pad_h


def padded_extent(scale, pad, axis=None):
    """Half-extents (a) of an RBC of scale ``s`` padded by ``pad`` (on ``rho`` and ``h``).

    Without ``axis``: ``(4 s + pad, 1.3 s + 1.2 pad)``, the radius and the half-height of the
    cylinder about its axis that holds it (at ``rho = 4 s + pad`` the padded surface lies at
    ``h = 0.5 s + 0.2 rho + pad``). With its unit ``axis`` (shape ``(..., 3)``): that cylinder's
    half-widths along x, y and z, the padded RBC's bounding box. Works on scalars and arrays;
    compiled kernels call it without ``axis``.
    """
    rho = RIM_RADIUS * scale + pad
    h = HALF_HEIGHT * scale + (1.0 + RIM_SLOPE) * pad
    if axis is None:
        return rho, h
    return rho * np.sqrt(np.maximum(0.0, 1.0 - axis**2)) + h * np.abs(axis)


@overload(padded_extent, jit_options={"cache": True})
def _padded_extent_kernel(scale, pad, axis=None):
    """The same function inside compiled kernels (scalars, no ``axis``)."""
    if axis is None or isinstance(axis, types.NoneType | types.Omitted):
        return padded_extent
    return None


def rbc_volume(scale: np.ndarray | float) -> np.ndarray | float:
    """Volume of an unpadded RBC of scale ``s`` in a^3."""
    return VOLUME_COEFF * np.asarray(scale, dtype=np.float64) ** 3


def bounding_radius(scale: np.ndarray | float, pad: float) -> np.ndarray | float:
    """Radius of the sphere about the centre that holds the RBC padded by ``pad``."""
    return np.hypot(*padded_extent(np.asarray(scale, dtype=np.float64), pad))


def pack_rbcs(centres: np.ndarray, axes: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """Rows ``(cx, cy, cz, nx, ny, nz, s)``: the layout the compiled kernels read."""
    return np.ascontiguousarray(
        np.column_stack(
            [
                np.asarray(centres, np.float64).reshape(-1, 3),
                np.asarray(axes, np.float64).reshape(-1, 3),
                np.asarray(scales, np.float64).reshape(-1),
            ]
        )
    )


def random_axes(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` unit vectors uniform on the sphere."""
    v = rng.standard_normal((n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


@njit(cache=True)
def _contains_many(rbcs, pts, pad_rho, pad_h, out):
    for i in range(pts.shape[0]):
        hit = False
        for j in range(rbcs.shape[0]):
            if rbc_contains(rbcs, j, pts[i, 0], pts[i, 1], pts[i, 2], pad_rho, pad_h):
                hit = True
                break
        out[i] = hit


def rbcs_contain(
    centres: np.ndarray,
    axes: np.ndarray,
    scales: np.ndarray,
    points: np.ndarray,
    pad: float = 1.0,
    pad_h: float | None = None,
) -> np.ndarray:
    """Brute force over all RBCs: which points lie in any RBC padded by ``pad``
    (the SPEC's padding, the same ``pad`` on ``rho`` and ``h``; ``pad_h``, if given, on ``h``
    instead, as the placement's raster pads). A reference for tests."""
    pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
    out = np.empty(pts.shape[0], dtype=np.bool_)
    _contains_many(pack_rbcs(centres, axes, scales), pts, float(pad), float(pad if pad_h is None else pad_h), out)
    return out.reshape(np.shape(points)[:-1])
