# @package _global_
# A vessels_robust_chain link that also trains where the policy is used (issue 8): half the
# episodes take their target as Algorithm 1 sets it, d_s = 13-30 a ahead on a random straight,
# centreline or helical path through the start (env.task.path_fraction). Everything else is
# the chain link's (warm start from vessels_robust, lr 1e-4, sigma 0.2 -> 0.05, R12 drawn
# most, 81 min), so the chain link is its control at equal wall clock.
#   microbot-train experiment=ablation/vessels_robust_path
defaults:
  - /experiment/ablation/vessels_robust_chain
  - _self_
name: vessels_robust_path
env:
  task:
    path_fraction: 0.5
    lookahead: [13.0, 30.0]
