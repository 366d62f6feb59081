# @package _global_
# A vessels_robust_chain link with n-step targets (issue 8). make held found the critic of
# vessels_robust ~30 return units optimistic where robots are held behind cells: its one-step
# target bootstraps from Q(s', mu(s')), its own guess that the actor moves on from s'. With
# algo.her.n_steps 8 the target sums the 8 rewards the robot actually collected (for real and
# relabelled goals alike: microbot_rl.nav.replay) before it bootstraps, so a stall shows in the
# target. Everything else is the chain link's (warm start from vessels_robust, lr 1e-4,
# sigma 0.2 -> 0.05, 81 min), which is its control.
#   microbot-train experiment=ablation/vessels_robust_nstep
defaults:
  - /experiment/ablation/vessels_robust_chain
  - _self_
name: vessels_robust_nstep
algo:
  her:
    n_steps: 8
