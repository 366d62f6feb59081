# @package params.recovery
# The recovery rule of cases with recovery: true, chosen on validation maps (make recovery):
# a stalled robot (less than min_progress a in window control steps) is routed along a shortest
# path through the free space within its sensing range (microbot_rl/control/follower.py).
mode: sensed
window: 15             # control steps looked back for progress
min_progress: 4.0      # a
detour_distance: 10.0  # a (mode random: how far the random free point lies)
detour_steps: 10       # control steps of a detour
seed: 0
sensed_range: 13.75    # a: the sphere inscribed in the sensor cube (11 voxels of 2.5 a)
resolution: 1.0        # a: the planning grid's voxel
carrot: 4.0            # a: how far ahead on the planned route the target is set
