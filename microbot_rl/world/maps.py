"""Building the scene a world spec asks for, with an on-disk cache of placed maps."""

from __future__ import annotations

import functools
from pathlib import Path

from microbot_rl.errors import CheckpointError
from microbot_rl.world.rbc_packing import place_rbcs_packed
from microbot_rl.world.rbc_placement import place_rbcs
from microbot_rl.world.scene import Scene
from microbot_rl.world.spec import WorldSpec

#: The version of each placement's code (``world.placement``). Bump one whenever a change to it
#: places any seed's RBCs differently: cached maps placed by another version are placed again.
PLACEMENT_VERSIONS = {"sequential": 1, "packed": 1}


def placement_tag(spec: WorldSpec) -> str:
    """What a cached map of ``spec`` must have been placed by (stored in its file)."""
    return f"{spec.placement}-v{PLACEMENT_VERSIONS[spec.placement]}"


def make_scene(spec: WorldSpec, scene_dir: str | Path | None = None) -> Scene:
    """The scene ``spec`` asks for: RBCs placed at ``spec.rbc_fraction`` by ``spec.seed``, by
    random sequential addition or packed (``spec.placement``).

    With ``scene_dir`` set, the map is cached as ``<scene_dir>/<spec.name>.npz``. The name is
    derived from every field of the spec and a cached file is used only if the spec stored in
    it equals ``spec`` and it was placed by today's placement code (:func:`placement_tag`);
    otherwise (or if it is unreadable) the scene is placed again and the file rewritten, so the
    cache always returns exactly the scene a fresh machine would place.
    """
    if not isinstance(spec, WorldSpec):
        raise TypeError(f"make_scene takes a WorldSpec, not {type(spec).__name__}")
    if scene_dir is not None:
        path = Path(scene_dir) / f"{spec.name}.npz"
        if path.exists():
            try:
                scene = Scene.load(path)
            except CheckpointError:
                scene = None
            if scene is not None and scene.spec == spec and scene.placed_by == placement_tag(spec):
                return scene
    place = place_rbcs_packed if spec.placement == "packed" else place_rbcs
    scene = place(spec.vessel, spec.rbc_fraction, spec.seed, voxel=spec.placement_voxel, grid_fine=spec.grid_fine)
    scene.placed_by = placement_tag(spec)
    if scene_dir is not None:
        scene.save(scene_dir)
    return scene


@functools.lru_cache(maxsize=24)
def placed_map(spec: WorldSpec, scene_dir: str | None = None) -> Scene:
    """:func:`make_scene`, kept in memory for the next user in the same process: a sweep's
    figure cases share their maps (learned, direct, oracle, moving RBCs), the jobs of a
    training multirun share their mixture, and reading a map of 500 a and building its grids
    takes 0.5-3 s. Nothing mutates a placed map (moving RBCs move a copy), so sharing it is
    safe; 24 maps hold ~1 GB at most (the training mixture and its validation maps are ~18)."""
    return make_scene(spec, scene_dir)
