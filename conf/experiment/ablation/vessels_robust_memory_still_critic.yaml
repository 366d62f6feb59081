# @package _global_
# Asymmetric critic (issue 20): the figure policy, vessels_robust_memory_still, continued with a
# critic that also reads a larger cube about the robot (21^3 voxels of 2.5 a: 52.5 a, against
# the actor's 27.5 a), so it can see the way round a cell that the actor's cube cuts off. The
# actor reads only its own sensor and memory, as deployed. The cube depends on the robot's state
# only, never on the goal, so HER's relabelling leaves it correct. The critic's new branch starts
# with a zero readout: the first critic is exactly the parent's. Its control, at equal wall
# clock, is vessels_robust_memory_still_more.
#   microbot-train experiment=ablation/vessels_robust_memory_still_critic
defaults:
  - /experiment/vessels_robust_memory_still
  - _self_
name: vessels_robust_memory_still_critic
init_from: ${paths.root}/results/policies/vessels_robust_memory_still/policy.safetensors
ship_dir: ${paths.root}/results/ablation/${name}   # ablation runs ship beside their committed provenance
max_wall_clock_s: 2400   # 40 min, as the control
env:
  critic_sensor:
    _target_: microbot_rl.world.voxel_sensor.VoxelSensor
    size: 21
    voxel_width: 2.5
