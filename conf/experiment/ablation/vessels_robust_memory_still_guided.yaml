# @package _global_
# Guided exploration (issue 20): the figure policy, vessels_robust_memory_still, continued with
# its own recipe in the noise-free world, where each stalled robot is steered for a few control
# steps along the route the sensed recovery rule plans (conf/guide/sensed.yaml). The escapes land
# in the replay buffer with the episode's goal, so the critic learns what they are worth and the
# actor, which alone is evaluated and shipped, can learn them without the rule. Its control, at
# equal wall clock, is vessels_robust_memory_still_more.
#   microbot-train experiment=ablation/vessels_robust_memory_still_guided
defaults:
  - /experiment/vessels_robust_memory_still
  - override /guide: sensed
  - _self_
name: vessels_robust_memory_still_guided
init_from: ${paths.root}/results/policies/vessels_robust_memory_still/policy.safetensors
ship_dir: ${paths.root}/results/ablation/${name}   # ablation runs ship beside their committed provenance
max_wall_clock_s: 2400   # 40 min, as the control
