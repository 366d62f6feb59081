# @package _global_
# The control of vessels_robust_memory_still (issue 20): the shipped vessels_robust continued in
# the noise-free world with the same recipe and the same number of steps, without memory, so
# the two differ only in what the policy can know.
#   microbot-train experiment=ablation/vessels_robust_still
defaults:
  - /experiment/ablation/vessels_robust_chain
  - _self_
name: vessels_robust_still
total_timesteps: 114_553   # vessels_robust_memory_still's steps
max_wall_clock_s: 5400
physics:
  noise: false
