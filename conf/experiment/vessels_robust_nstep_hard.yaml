# @package _global_
# vessels_robust_hard (half the targets behind a cell, HER relabelling 1 in 2) with the n-step
# targets of vessels_robust_nstep (issue 8): the episodes in which robots are held, and targets
# that show the critic what holding costs. vessels_robust_hard is its control.
#   microbot-train experiment=vessels_robust_nstep_hard
defaults:
  - vessels_robust_hard
  - _self_
name: vessels_robust_nstep_hard
algo:
  her:
    n_steps: 8
