# @package _global_
# A vessels_robust_chain link aimed at the episodes in which a robot is held behind cells
# (issue 8). In them the critic of vessels_robust rates a robot pressed against a cell as
# ~distance / v_sp from arrival (Q ~ -3 after 100 steps stuck 7 a away, the true value is
# ~ -63): HER's relabelled goals, which the robot always reached, outnumber the real goals
# that teach the cost of being stuck. So half the episodes take a target behind a cell
# (env.task.blocked_fraction: the straight segment passes through an RBC) and HER relabels
# half of the samples instead of 4 in 5 (algo.her.n_sampled_goal 1). Everything else is the
# chain link's (warm start from vessels_robust, lr 1e-4, sigma 0.2 -> 0.05, 81 min).
#   microbot-train experiment=ablation/vessels_robust_hard
defaults:
  - /experiment/ablation/vessels_robust_chain
  - _self_
name: vessels_robust_hard
env:
  task:
    blocked_fraction: 0.5
algo:
  her:
    n_sampled_goal: 1
