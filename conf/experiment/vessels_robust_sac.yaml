# @package _global_
# SAC + HER from scratch on the robust mixture (noise on), for the algorithm comparison at
# equal wall clock with vessels_robust_td3 (81 min): microbot-train experiment=vessels_robust_sac
defaults:
  - vessels_robust
  - override /algo: sac_her
  - _self_
name: vessels_robust_sac
init_from: null
total_timesteps: 250_000
max_wall_clock_s: 4860
algo:
  learning_starts: 2_000
  noise: null   # SAC explores through its own stochastic policy
curriculum:
  t_s: 0.3
  t_d: 800
