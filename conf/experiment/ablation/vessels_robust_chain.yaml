# @package _global_
# The next link of the vessels_robust warm-start chain (issue 8): a fresh replay buffer, the
# weights of the shipped vessels_robust, a lower learning rate and less exploration noise for
# fine-tuning, and the narrow vessels (R12, R25 at 12 %) drawn most. Its parent hash and
# command are recorded in provenance.json, and its total training time adds its ancestors'.
#   microbot-train experiment=ablation/vessels_robust_chain
defaults:
  - /experiment/vessels_robust
  - _self_
name: vessels_robust_chain
init_from: ${paths.root}/results/policies/vessels_robust/policy.safetensors
ship_dir: ${paths.root}/results/ablation/${name}   # ablation runs ship beside their committed provenance
total_timesteps: 200_000
max_wall_clock_s: 4860   # 81 min, as vessels_robust
env:
  maps:   # the narrow vessels drawn most
    R25_f12_s0: {weight: 1.5}
    R12_f10_s0: {weight: 2.5}
    R12_f10_s1: {weight: 2.5}
algo:
  learning_rate: 1.0e-4
  learning_starts: 5_000
  noise:
    sigma_start: 0.2
    sigma_end: 0.05
    decay_steps: 80_000
curriculum:
  t_s: 0.8
  t_d: 200
