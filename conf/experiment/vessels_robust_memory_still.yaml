# @package _global_
# The figure policy (issue 20): motion memory trained without the noise's help.
# vessels_robust_memory (the shipped vessels_robust with the robot's last 4 control steps in its
# observation) continued in the authors' noise-free world, where a robot held behind an RBC
# stays held unless the policy itself turns away, so the trap that only Brownian noise gets it
# out of must be learnt away. Its parent's weights are not shipped: train
# experiment=ablation/vessels_robust_memory first (provenance.json records the chain).
#   microbot-train experiment=vessels_robust_memory_still
defaults:
  - /experiment/ablation/vessels_robust_memory
  - _self_
name: vessels_robust_memory_still
init_from: ${paths.root}/results/ablation/vessels_robust_memory/policy.safetensors
ship_dir: ${paths.root}/results/policies/${name}
max_wall_clock_s: 2400   # 40 min
physics:
  noise: false
