"""microbot_rl: hierarchical deep RL navigation of microrobots in 3D blood vessels.

Units everywhere: lengths in robot radii ``a`` (1 a = 0.5 µm), time in ``tau = 1 / D_r``.

The world's names are importable from here lazily (``from microbot_rl import Scene``): importing
the package registers the Gymnasium ids and loads no numba, so a command line entry point
(:mod:`microbot_rl.cli`) sets numba's thread count before numba loads.
"""

import importlib

import gymnasium

from microbot_rl.errors import CheckpointError as CheckpointError
from microbot_rl.errors import ConfigError as ConfigError
from microbot_rl.errors import PlacementError as PlacementError

#: Gymnasium ids registered on import, usable with ``gymnasium.make``. The episode length is
#: gymnasium's ``TimeLimit`` (100 steps; ``gymnasium.make(id, max_episode_steps=N)``), so the env
#: itself is made without one.
ENV_IDS = ("microbot_rl/FreeSpaceNav-v0", "microbot_rl/VesselNav-v0", "microbot_rl/VesselNetworkNav-v0")
for _id, _entry in zip(ENV_IDS, ("freespace_env", "vessel_env", "vessel_network_env"), strict=True):
    if _id not in gymnasium.registry:
        gymnasium.register(
            _id,
            entry_point=f"microbot_rl.nav.registration:{_entry}",
            max_episode_steps=100,
            kwargs={"max_episode_steps": None},
        )

#: Public name -> the module that defines it, imported on first use.
_WHERE = {
    "CurvedVessel": "microbot_rl.world.vessel",
    "FreeSpace": "microbot_rl.world.vessel",
    "RBCMotion": "microbot_rl.world.rbc_motion",
    "RobotParams": "microbot_rl.world.robot",
    "Scene": "microbot_rl.world.scene",
    "Simulator": "microbot_rl.world.simulator",
    "StraightVessel": "microbot_rl.world.vessel",
    "Vessel": "microbot_rl.world.vessel",
    "VoxelSensor": "microbot_rl.world.voxel_sensor",
    "WorldSpec": "microbot_rl.world.spec",
    "make_scene": "microbot_rl.world.maps",
    "place_rbcs": "microbot_rl.world.rbc_placement",
}

__all__ = sorted(["ENV_IDS", "CheckpointError", "ConfigError", "PlacementError", *_WHERE])


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(_WHERE[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_WHERE})
