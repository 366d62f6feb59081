"""microbot_rl: hierarchical deep RL navigation of microrobots in 3D blood vessels.

Units everywhere: lengths in robot radii ``a`` (1 a = 0.5 µm), time in ``tau = 1 / D_r``.
"""

import gymnasium

from microbot_rl.errors import CheckpointError, ConfigError, PlacementError
from microbot_rl.world.maps import make_scene
from microbot_rl.world.rbc_motion import RBCMotion
from microbot_rl.world.rbc_placement import place_rbcs
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene
from microbot_rl.world.simulator import Simulator
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import CurvedVessel, FreeSpace, StraightVessel, Vessel
from microbot_rl.world.voxel_sensor import VoxelSensor

#: Gymnasium ids registered on import, usable with ``gymnasium.make``. The episode length is
#: gymnasium's ``TimeLimit`` (100 steps; ``gymnasium.make(id, max_episode_steps=N)``), so the env
#: itself is made without one.
ENV_IDS = ("microbot_rl/FreeSpaceNav-v0", "microbot_rl/VesselNav-v0")
for _id, _entry in zip(ENV_IDS, ("freespace_env", "vessel_env"), strict=True):
    if _id not in gymnasium.registry:
        gymnasium.register(
            _id,
            entry_point=f"microbot_rl.nav.registration:{_entry}",
            max_episode_steps=100,
            kwargs={"max_episode_steps": None},
        )

__all__ = [
    "ENV_IDS",
    "CheckpointError",
    "ConfigError",
    "CurvedVessel",
    "FreeSpace",
    "PlacementError",
    "RBCMotion",
    "RobotParams",
    "Scene",
    "Simulator",
    "StraightVessel",
    "Vessel",
    "VoxelSensor",
    "WorldSpec",
    "make_scene",
    "place_rbcs",
]
