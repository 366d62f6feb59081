# @package _global_
# Memory (issue 20): the observation carries the robot's last 4 control steps (displacements
# in free steps, in its current steering frame, and the actions that made them), so the policy
# can tell "pressed against an RBC" from "about to pass it". Warm-started from the shipped
# vessels_robust with the recipe of its control, vessels_robust_chain: the new inputs start
# with zero weights, so the first policy is exactly the parent's.
#   microbot-train experiment=ablation/vessels_robust_memory
defaults:
  - /experiment/ablation/vessels_robust_chain
  - _self_
name: vessels_robust_memory
max_wall_clock_s: 4200   # 70 min
env:
  history: 4
