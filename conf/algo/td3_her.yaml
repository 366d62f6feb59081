# SB3 TD3 + HerReplayBuffer: DDPG with twin critics, delayed actor updates and target-policy
# smoothing (Fujimoto et al. 2018); the rest as ddpg_her, so runs differ only in the algorithm.
defaults:
  - ddpg_her
  - _self_
name: td3
policy_delay: 2
target_policy_noise: 0.2
target_noise_clip: 0.5
