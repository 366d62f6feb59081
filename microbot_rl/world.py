"""Building scenes from configuration, with an on-disk cache of placed maps."""

from __future__ import annotations

from pathlib import Path

from microbot_rl.errors import check_int
from microbot_rl.rbc_placement import place_rbcs
from microbot_rl.scene import Scene, map_name
from microbot_rl.vessel import Vessel


def make_scene(
    vessel: Vessel,
    rbc_fraction: float = 0.0,
    seed: int = 0,
    scene_dir: str | None = None,
    grid_fine: float = 0.5,
    placement_voxel: float = 0.4,
) -> Scene:
    """A scene with RBCs placed at ``rbc_fraction`` by ``seed``.

    With ``scene_dir`` set, the placed map is stored as ``<scene_dir>/<name>.npz`` (the name
    holds the vessel, fraction and seed) and loaded from there next time, so experiments run on
    fixed, reproducible maps.
    """
    seed = check_int("world.seed", seed, 0)
    if rbc_fraction == 0:
        return Scene(vessel, seed=seed, grid_fine=grid_fine)
    if scene_dir is not None:
        path = Path(scene_dir) / f"{map_name(vessel, rbc_fraction, seed)}.npz"
        if path.exists():
            return Scene.load(path)
    scene = place_rbcs(vessel, rbc_fraction, seed, voxel=placement_voxel, grid_fine=grid_fine)
    if scene_dir is not None:
        scene.save(path)
    return scene
