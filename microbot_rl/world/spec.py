"""The world spec: the one description of a map, from which its name and its scene follow.

A :class:`WorldSpec` holds everything that determines a placed scene (the vessel and every
parameter of it, the requested RBC fraction, the placement method and seed and the grid
settings). Its
:attr:`~WorldSpec.name` is derived from every field, so two specs share a map file only if
they ask for the same scene; :func:`microbot_rl.world.maps.make_scene` builds or loads it.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from typing import Any

from microbot_rl.errors import ConfigError, check_int, check_range
from microbot_rl.world.vessel import Vessel

#: Highest RBC volume fraction a spec accepts. Random sequential addition of these thin discs
#: jams near 15 % in R50 and lower in narrow vessels; placement says so within seconds.
MAX_RBC_FRACTION = 0.25
#: Placement seeds by use, bounds inclusive: training maps; validation maps (model selection,
#: the learning curve, the look-ahead and recovery studies); figure and test maps, never
#: trained or selected on.
SEED_BANDS: dict[str, tuple[int, int]] = {"training": (0, 999), "validation": (2000, 2999), "figure": (3000, 6999)}


def check_map_seeds(key: str, seeds: Sequence[int], band: str = "figure", band_key: str = "params.seed_band") -> list[int]:
    """``seeds`` as ints, if there is one or more and each lies in the :data:`SEED_BANDS` band
    named ``band``.

    :raises ConfigError: naming ``key`` for a seed outside the band (or none), ``band_key`` for
        an unknown band
    """
    if band not in SEED_BANDS:
        raise ConfigError(band_key, band, f"one of {list(SEED_BANDS)}")
    lo, hi = SEED_BANDS[band]
    seeds = [int(s) for s in seeds]
    bad = [s for s in seeds if not lo <= s <= hi]
    if bad or not seeds:
        raise ConfigError(key, bad or seeds, f"one or more map seeds in [{lo}, {hi}] ({band} maps)")
    return seeds


#: Highest fraction the packed placement accepts (:mod:`microbot_rl.world.rbc_packing`). It
#: reaches 25 % in R25 and R50 (tested); above, the growth may jam first (a short R25 H40
#: jammed near 28 %), which :class:`PlacementError` reports with the fraction reached.
MAX_PACKED_FRACTION = 0.30
#: ``world.placement``: how RBCs are placed, with the highest fraction each accepts.
#: ``sequential`` (the default, every published map) is random sequential addition
#: (:mod:`~microbot_rl.world.rbc_placement`); ``packed`` grows them from small
#: (:mod:`~microbot_rl.world.rbc_packing`) and reaches physiological hematocrit.
PLACEMENTS = {"sequential": MAX_RBC_FRACTION, "packed": MAX_PACKED_FRACTION}


def check_placement(placement: str, rbc_fraction: float) -> tuple[str, float]:
    """``world.placement`` one of :data:`PLACEMENTS` and ``world.rbc_fraction`` within what it
    can reach; needs no vessel, so a world that builds its vessel (a network) checks first.

    :raises ConfigError: naming ``world.placement`` for an unknown method, else
        ``world.rbc_fraction`` for a fraction above the method's ceiling
    """
    if placement not in PLACEMENTS:
        raise ConfigError("world.placement", placement, " or ".join(PLACEMENTS))
    fraction = check_range("world.rbc_fraction", rbc_fraction, 0.0)
    ceiling = PLACEMENTS[placement]
    if fraction > ceiling:
        better = [k for k, v in PLACEMENTS.items() if v >= fraction]
        hint = f"; world.placement={better[0]} reaches it" if better else ""
        raise ConfigError("world.rbc_fraction", rbc_fraction, f"[0.0, {ceiling}] with world.placement={placement}{hint}")
    return placement, fraction


class WorldSpec:
    """A vessel with red blood cells placed at ``rbc_fraction`` by ``seed``; immutable.

    (A plain class rather than a dataclass: OmegaConf would turn a dataclass inside a Hydra
    config back into a config node, while a spec must stay a spec.)

    :param vessel: the lumen (any registered :class:`~microbot_rl.world.vessel.Vessel`)
    :param rbc_fraction: requested RBC volume / lumen volume, in ``[0, PLACEMENTS[placement]]``
    :param seed: placement seed; :data:`SEED_BANDS` gives the band of each use (training maps
        < 1000, validation 2000-2999, figures and tests 3000-6999)
    :param grid_fine: edge of the query grid's cells (a); speed and memory only
    :param placement_voxel: edge of the occupancy grid that keeps RBCs apart (a)
    :param placement: ``sequential`` or ``packed`` (:data:`PLACEMENTS`); a sequential spec's
        dict, digest and name are those it had before the field existed, so every map placed
        then keeps its file
    """

    __slots__ = ("grid_fine", "placement", "placement_voxel", "rbc_fraction", "seed", "vessel")
    vessel: Vessel
    rbc_fraction: float
    seed: int
    grid_fine: float
    placement_voxel: float
    placement: str

    def __init__(
        self,
        vessel: Vessel,
        rbc_fraction: float = 0.0,
        seed: int = 0,
        grid_fine: float = 0.5,
        placement_voxel: float = 0.4,
        placement: str = "sequential",
    ) -> None:
        if not isinstance(vessel, Vessel):
            raise TypeError(f"world.vessel must be a Vessel, not {type(vessel).__name__}")
        placement, rbc_fraction = check_placement(placement, rbc_fraction)
        values = {
            "vessel": vessel,
            "placement": placement,
            "rbc_fraction": rbc_fraction,
            "seed": check_int("world.seed", seed, 0),
            "grid_fine": check_range("world.grid_fine", grid_fine, 0.1, 10.0),
            "placement_voxel": check_range("world.placement_voxel", placement_voxel, 0.05, 2.0),
        }
        for k, v in values.items():
            object.__setattr__(self, k, v)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"WorldSpec is immutable; use .replace({name}=...)")

    def __eq__(self, other: object) -> bool:
        return isinstance(other, WorldSpec) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(self.digest)

    def __repr__(self) -> str:
        return (
            f"WorldSpec({self.vessel!r}, rbc_fraction={self.rbc_fraction!r}, "
            f"seed={self.seed!r}, grid_fine={self.grid_fine!r}, "
            f"placement_voxel={self.placement_voxel!r}"
            + ("" if self.placement == "sequential" else f", placement={self.placement!r}")
            + ")"
        )

    def __reduce__(self):
        return (WorldSpec, (self.vessel, self.rbc_fraction, self.seed, self.grid_fine, self.placement_voxel, self.placement))

    def replace(self, **changes: Any) -> WorldSpec:
        """A copy with some fields changed (validated again)."""
        fields = {k: getattr(self, k) for k in ("vessel", "rbc_fraction", "seed", "grid_fine", "placement_voxel", "placement")}
        unknown = set(changes) - set(fields)
        if unknown:
            raise TypeError(f"WorldSpec has no field {sorted(unknown)[0]!r}")
        return WorldSpec(**{**fields, **changes})

    def to_dict(self) -> dict[str, Any]:
        """The fields; ``placement`` only where it is not the default ``sequential``."""
        d = {
            "vessel": self.vessel.to_dict(),
            "rbc_fraction": self.rbc_fraction,
            "seed": self.seed,
            "grid_fine": self.grid_fine,
            "placement_voxel": self.placement_voxel,
        }
        if self.placement != "sequential":
            d["placement"] = self.placement
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> WorldSpec:
        d = dict(d)
        return cls(vessel=Vessel.from_dict(d.pop("vessel")), **d)

    @property
    def digest(self) -> str:
        """Eight hex digits of a hash over every field (floats by their exact ``repr``)."""
        blob = json.dumps(self.to_dict(), sort_keys=True, default=repr)
        return hashlib.sha256(blob.encode()).hexdigest()[:8]

    @property
    def name(self) -> str:
        """File-name stem, readable and unique, e.g. ``R50_H100_f0.1_seed3_1f0c9a2e``."""
        return f"{self.vessel.label()}_f{self.rbc_fraction:g}_seed{self.seed}_{self.digest}"
