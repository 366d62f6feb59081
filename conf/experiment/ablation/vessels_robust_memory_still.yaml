# @package _global_
# Memory without the noise's help (issue 20): vessels_robust_memory continued in the authors'
# noise-free world, where a robot held behind an RBC stays held unless the policy itself turns
# away, so the trap that only Brownian noise gets it out of must be learnt away.
#   microbot-train experiment=ablation/vessels_robust_memory_still
defaults:
  - /experiment/ablation/vessels_robust_memory
  - _self_
name: vessels_robust_memory_still
init_from: ${paths.root}/results/ablation/vessels_robust_memory/policy.safetensors
max_wall_clock_s: 2400   # 40 min
physics:
  noise: false
