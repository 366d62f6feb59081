"""The world: robot physics, vessels, red blood cells, scenes, the voxel sensor, the simulator.

Everything here is physics, geometry and sensing; nothing knows about learning or control.
"""

from microbot_rl.world import network  # noqa: F401  (registers the "network" vessel type)
from microbot_rl.world.maps import make_scene
from microbot_rl.world.spec import WorldSpec

__all__ = ["WorldSpec", "make_scene"]
