"""microbot_rl: hierarchical deep RL navigation of microrobots in 3D blood vessels.

Units everywhere: lengths in robot radii ``a`` (1 a = 0.5 µm), time in ``tau = 1 / D_r``.
"""

from microbot_rl.errors import CheckpointError, ConfigError, PlacementError
from microbot_rl.rbc_placement import RBCMotion, place_rbcs
from microbot_rl.robot import RobotParams
from microbot_rl.scene import Scene
from microbot_rl.simulator import Simulator
from microbot_rl.vessel import CurvedVessel, FreeSpace, StraightVessel, Vessel
from microbot_rl.voxel_sensor import VoxelSensor
from microbot_rl.world import make_scene

__all__ = [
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
    "make_scene",
    "place_rbcs",
]
