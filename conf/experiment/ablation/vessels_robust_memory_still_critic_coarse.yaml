# @package _global_
# The asymmetric critic at the actor's cost (issue 20): as vessels_robust_memory_still_critic,
# but the critic's own cube is 11^3 voxels of 5 a (55 a across, as many voxels as the actor's
# 27.5 a cube) instead of 21^3 of 2.5 a, whose convolutions made each update about three times
# dearer. Its control at equal wall clock is vessels_robust_memory_still_more.
#   microbot-train experiment=ablation/vessels_robust_memory_still_critic_coarse
defaults:
  - /experiment/ablation/vessels_robust_memory_still_critic
  - _self_
name: vessels_robust_memory_still_critic_coarse
env:
  critic_sensor:
    size: 11
    voxel_width: 5.0
