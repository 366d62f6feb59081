# @package _global_
# The control of vessels_robust_memory_still_critic (issue 20): the figure policy,
# vessels_robust_memory_still, continued with its own recipe for the same wall clock, so that a
# gain of the asymmetric critic is not just more training.
#   microbot-train experiment=ablation/vessels_robust_memory_still_more
defaults:
  - /experiment/vessels_robust_memory_still
  - _self_
name: vessels_robust_memory_still_more
init_from: ${paths.root}/results/policies/vessels_robust_memory_still/policy.safetensors
ship_dir: ${paths.root}/results/ablation/${name}   # ablation runs ship beside their committed provenance
max_wall_clock_s: 2400   # 40 min, as vessels_robust_memory_still_critic
