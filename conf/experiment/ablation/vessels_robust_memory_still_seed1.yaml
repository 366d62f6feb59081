# @package _global_
# The second seed of vessels_robust_memory_still (issue 20): vessels_robust_memory_seed1
# continued in the noise-free world with the same recipe and the same number of steps.
#   microbot-train experiment=ablation/vessels_robust_memory_still_seed1
defaults:
  - /experiment/vessels_robust_memory_still
  - _self_
name: vessels_robust_memory_still_seed1
seed: 1
init_from: ${paths.root}/results/ablation/vessels_robust_memory_seed1/policy.safetensors
ship_dir: ${paths.root}/results/ablation/${name}   # ablation runs ship beside their committed provenance
total_timesteps: 114_553   # vessels_robust_memory_still's steps
max_wall_clock_s: 5400
