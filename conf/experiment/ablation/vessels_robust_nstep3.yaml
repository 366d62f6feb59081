# @package _global_
# vessels_robust_nstep with 3-step targets (issue 8). With 8 the policy got worse within 50 k
# steps (R50 steps over optimal ~2.2 against the chain's ~1.7): summed over 8 steps the
# exploration noise's effect on the return drowns the one action's, so the critic's action
# gradient, which is all DDPG's actor learns from, weakens. 3 steps still put the first
# rewards of a stall into the target.
#   microbot-train experiment=ablation/vessels_robust_nstep3
defaults:
  - /experiment/ablation/vessels_robust_nstep
  - _self_
name: vessels_robust_nstep3
algo:
  her:
    n_steps: 3
