# @package guide
# Guided exploration (microbot_rl/control/guide.py): during training, a robot that stalls is
# steered for a few control steps along the route the sensed recovery rule plans, and those
# transitions are stored with the episode's own goal. Never used when the policy is evaluated or
# deployed. The defaults are the figures' recovery rule (conf/figure/recovery/sensed.yaml).
_target_: microbot_rl.control.guide.SensedGuide
window: 15             # control steps looked back for progress
min_progress: 4.0      # a
detour_steps: 10       # control steps a guided detour lasts at most
sensed_range: 13.75    # a: the sphere inscribed in the sensor cube (11 voxels of 2.5 a)
resolution: 1.0        # a: the planning grid's voxel
carrot: 4.0            # a: how far ahead on the route the acted-for target is
share: 1.0             # probability that a stall is guided
seed: 0
