"""Vessel lumens: free space, a straight cylinder, a curved vessel of varying radius, a network.

All lengths are in robot radii ``a`` (1 a = 0.5 µm). Every vessel answers one question for
arrays of points, :meth:`Vessel.outside`: is the point outside the lumen shrunk by a padding?
With the default padding of one robot radius on the side wall this is the SPEC's rule for a
robot centre (``rho > R - 1`` or ``z`` outside ``[0, H]``).

The same test is compiled for the simulator's kernels as :func:`lumen_outside`; vessels only
carry a kind code and a parameter vector for it, so there is one implementation of each shape.
A vessel network (:mod:`microbot_rl.world.network`) is the ``NETWORK`` kind, compiled in
:mod:`microbot_rl.world.round_cones`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np
from numba import njit

from microbot_rl.errors import ConfigError, check_range
from microbot_rl.world.round_cones import network_outside

FREE, STRAIGHT, CURVED, NETWORK = 0, 1, 2, 3


@njit(cache=True, _nrt=False)
def curved_axis(vp: np.ndarray, z: float) -> tuple[float, float]:
    """Centreline offset ``y_c(z)`` and radius ``R(z)`` of a curved vessel."""
    return vp[0] * math.cos(vp[1] * z), vp[2] * math.cos(vp[3] * z) + vp[4]


@njit(cache=True, _nrt=False)
def lumen_outside(kind: int, vp: np.ndarray, x: float, y: float, z: float, wall_pad: float, end_pad: float) -> bool:
    """True if ``(x, y, z)`` lies outside the lumen shrunk by ``wall_pad`` (side) and ``end_pad``
    (closed ends)."""
    if kind == FREE:
        return False
    if kind == STRAIGHT:
        r = vp[0] - wall_pad
        return x * x + y * y > r * r or z < end_pad or z > vp[1] - end_pad
    if kind == NETWORK:
        return network_outside(vp, x, y, z, wall_pad, end_pad)
    yc, radius = curved_axis(vp, z)
    r = radius - wall_pad
    dy = y - yc
    return x * x + dy * dy > r * r or z < end_pad or z > vp[5] - end_pad


@njit(cache=True)
def _outside_many(kind, vp, pts, wall_pad, end_pad, out):
    for i in range(pts.shape[0]):
        out[i] = lumen_outside(kind, vp, pts[i, 0], pts[i, 1], pts[i, 2], wall_pad, end_pad)


class Vessel(ABC):
    """A lumen in which robots and red blood cells live (lengths in ``a``)."""

    kind: ClassVar[int]
    name: ClassVar[str]

    @property
    @abstractmethod
    def params(self) -> np.ndarray:
        """Parameter vector read by :func:`lumen_outside`."""

    @abstractmethod
    def volume(self) -> float:
        """Lumen volume in ``a^3`` (the denominator of the RBC volume fraction)."""

    @abstractmethod
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned box ``(low, high)`` that contains the lumen."""

    @abstractmethod
    def to_dict(self) -> dict[str, Any]:
        """Constructor arguments, for saving a scene."""

    @abstractmethod
    def label(self) -> str:
        """Short readable tag for file names, e.g. ``R50_H100``."""

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Vessel) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(tuple(sorted(self.to_dict().items())))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.to_dict().items() if k != "type")
        return f"{type(self).__name__}({args})"

    def slope(self) -> float:
        """Bound on how fast the wall moves per unit step in ``z``: a point within ``d`` of a
        padded-by-``p`` test point is inside the lumen padded by ``p - d * (1 + slope)``."""
        return 0.0

    def outside(self, points: np.ndarray, wall_pad: float = 1.0, end_pad: float = 0.0) -> np.ndarray:
        """Boolean array: which of ``points`` (shape ``(..., 3)``) are outside the padded lumen."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
        out = np.empty(pts.shape[0], dtype=np.bool_)
        _outside_many(self.kind, self.params, pts, float(wall_pad), float(end_pad), out)
        return out.reshape(np.shape(points)[:-1])

    def sample_inside(self, rng: np.random.Generator, n: int, margin: float = 1.0) -> np.ndarray:
        """``n`` points uniform in the lumen shrunk by ``margin`` on the wall and the ends."""
        low, high = self.bounds()
        out = np.empty((0, 3))
        while len(out) < n:
            cand = rng.uniform(low, high, size=(max(2 * n, 64), 3))
            cand = cand[~self.outside(cand, margin, margin)]
            out = np.concatenate([out, cand])
        return out[:n]

    @staticmethod
    def from_dict(d: dict[str, Any]) -> Vessel:
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        kind = d.pop("type", None)
        if kind not in VESSELS:
            raise ValueError(f"unknown vessel type {kind!r}; known: {sorted(VESSELS)}")
        return VESSELS[kind](**d)


#: Vessel classes by :attr:`Vessel.name`; :func:`register_vessel` adds one.
VESSELS: dict[str, type[Vessel]] = {}


def register_vessel(cls: type[Vessel]) -> type[Vessel]:
    """Class decorator: make a vessel loadable from saved maps and specs by its ``name``."""
    VESSELS[cls.name] = cls
    return cls


@register_vessel
class FreeSpace(Vessel):
    """Unbounded free space; ``extent`` (a) only sizes the box used to sample start points."""

    kind = FREE
    name = "free"

    def __init__(self, extent: float = 100.0) -> None:
        self.extent = check_range("world.vessel.extent", extent, 0.0, low_inclusive=False)

    @property
    def params(self) -> np.ndarray:
        return np.zeros(1)

    def volume(self) -> float:
        return (2 * self.extent) ** 3

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.full(3, -self.extent), np.full(3, self.extent)

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.name, "extent": self.extent}

    def label(self) -> str:
        return f"free{self.extent:g}"


@register_vessel
class StraightVessel(Vessel):
    """Cylinder of radius ``R`` along ``z`` from 0 to ``H``, closed at both ends.

    :param radius: ``R`` in a (paper: 12, 25, 50 a = 6, 12.5, 25 µm); must exceed 1 a (the robot)
    :param length: ``H`` in a (training maps 100-200 a, test maps 500 a)
    """

    kind = STRAIGHT
    name = "straight"

    def __init__(self, radius: float, length: float) -> None:
        self.radius = check_range("world.vessel.radius", radius, 1.0, low_inclusive=False)
        self.length = check_range("world.vessel.length", length, 0.0, low_inclusive=False)

    @property
    def params(self) -> np.ndarray:
        return np.array([self.radius, self.length])

    def volume(self) -> float:
        return math.pi * self.radius**2 * self.length

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        r = self.radius
        return np.array([-r, -r, 0.0]), np.array([r, r, self.length])

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.name, "radius": self.radius, "length": self.length}

    def label(self) -> str:
        return f"R{self.radius:g}_H{self.length:g}"


@register_vessel
class CurvedVessel(Vessel):
    """Vessel with a wavy axis and a varying radius (paper Fig. 3J-L).

    Axis ``x_c = 0, y_c = R1 cos(k1 z)``; radius ``R(z) = R0 cos(k2 z) + R_avg``; ``0 <= z <= L``.
    The wall distance is measured in the ``z`` cross-section, as in the authors' code.
    """

    kind = CURVED
    name = "curved"

    def __init__(
        self,
        amplitude: float = 5.0,
        k_axis: float = 0.05,
        radius_amplitude: float = 10.0,
        k_radius: float = 0.02,
        mean_radius: float = 25.0,
        length: float = 500.0,
    ) -> None:
        self.amplitude = check_range("world.vessel.amplitude", amplitude, 0.0)
        self.k_axis = check_range("world.vessel.k_axis", k_axis, 0.0)
        self.radius_amplitude = check_range("world.vessel.radius_amplitude", radius_amplitude, 0.0)
        self.k_radius = check_range("world.vessel.k_radius", k_radius, 0.0)
        self.mean_radius = check_range("world.vessel.mean_radius", mean_radius, 0.0, low_inclusive=False)
        self.length = check_range("world.vessel.length", length, 0.0, low_inclusive=False)
        if self.mean_radius - self.radius_amplitude <= 1.0:
            raise ConfigError(
                "world.vessel.mean_radius",
                mean_radius,
                f"> world.vessel.radius_amplitude + 1 = {self.radius_amplitude + 1} (the "
                "narrowest radius must exceed the robot radius)",
            )

    @property
    def params(self) -> np.ndarray:
        return np.array(
            [
                self.amplitude,
                self.k_axis,
                self.radius_amplitude,
                self.k_radius,
                self.mean_radius,
                self.length,
            ]
        )

    def radius_at(self, z: np.ndarray) -> np.ndarray:
        """Lumen radius ``R(z)`` in a."""
        return self.radius_amplitude * np.cos(self.k_radius * np.asarray(z)) + self.mean_radius

    def centreline(self, z: np.ndarray) -> np.ndarray:
        """Points ``(0, y_c(z), z)`` of the vessel axis, shape ``(..., 3)``."""
        z = np.asarray(z, dtype=np.float64)
        return np.stack([np.zeros_like(z), self.amplitude * np.cos(self.k_axis * z), z], axis=-1)

    def volume(self) -> float:
        z = np.linspace(0.0, self.length, 20001)
        return float(np.trapezoid(math.pi * self.radius_at(z) ** 2, z))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        rmax = self.mean_radius + self.radius_amplitude
        return (
            np.array([-rmax, -rmax - self.amplitude, 0.0]),
            np.array([rmax, rmax + self.amplitude, self.length]),
        )

    def slope(self) -> float:
        return self.amplitude * self.k_axis + self.radius_amplitude * self.k_radius

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": self.name,
            "amplitude": self.amplitude,
            "k_axis": self.k_axis,
            "radius_amplitude": self.radius_amplitude,
            "k_radius": self.k_radius,
            "mean_radius": self.mean_radius,
            "length": self.length,
        }

    def label(self) -> str:
        return f"curved_A{self.amplitude:g}_R{self.mean_radius:g}_H{self.length:g}"
