# @package _global_
# TD3 + HER from scratch on the robust mixture (noise on), for the algorithm comparison at
# equal wall clock: microbot-train experiment=vessels_robust_td3
defaults:
  - vessels_robust
  - override /algo: td3_her
  - _self_
name: vessels_robust_td3
init_from: null
algo:
  learning_starts: 2_000
  noise:
    sigma_start: 0.5
    decay_steps: 150_000
curriculum:
  t_s: 0.3
  t_d: 800
