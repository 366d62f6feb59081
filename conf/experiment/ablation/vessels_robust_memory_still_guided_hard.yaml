# @package _global_
# Guided exploration with more to rescue (issue 20): vessels_robust_memory_still_guided, with half
# of the targets drawn behind an RBC (env.task.blocked_fraction: the straight segment from the
# start passes through one), so stalls, and the guide's escapes, come more often.
# Without a guide, the same kind of targets did not move vessels_robust (ablation/vessels_robust_hard).
#   microbot-train experiment=ablation/vessels_robust_memory_still_guided_hard
defaults:
  - /experiment/ablation/vessels_robust_memory_still_guided
  - _self_
name: vessels_robust_memory_still_guided_hard
env:
  task:
    blocked_fraction: 0.5
