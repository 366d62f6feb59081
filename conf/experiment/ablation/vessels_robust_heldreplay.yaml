# @package _global_
# A vessels_robust_chain link that replays held transitions more (issue 8): 30 % of each batch
# comes from transitions in which the robot moved less than 1 a (a free step is 2 a), a robot
# pressed against a cell (algo.her.held_share; microbot_rl.nav.replay), against about a tenth
# drawn uniformly. make held found the critic most optimistic there; more updates on their
# -1 rewards are the direct remedy. One-step targets; everything else is the chain link's
# (warm start from vessels_robust, lr 1e-4, sigma 0.2 -> 0.05, 81 min), which is its control.
#   microbot-train experiment=ablation/vessels_robust_heldreplay
defaults:
  - /experiment/ablation/vessels_robust_chain
  - _self_
name: vessels_robust_heldreplay
algo:
  her:
    held_share: 0.3
