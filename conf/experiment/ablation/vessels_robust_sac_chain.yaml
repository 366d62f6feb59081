# @package _global_
# The next link of the SAC run (issue 8): vessels_robust_sac reached in 81 min from scratch
# what DDPG reached with 193 min of ancestry, and its learning curve was still falling when its
# clock stopped. This link starts from its weights with a fresh buffer, the entropy
# coefficient tuned on from the parent's last value (0.005; SB3 keeps it outside the policy's
# weights, so a plain warm start would reset it to 1 and wash the policy out), the chain's
# mixture and curriculum, and held replay (algo.her.held_share 0.3, the one change that moved
# make held's tail). 81 min: microbot-train experiment=ablation/vessels_robust_sac_chain
defaults:
  - /experiment/vessels_robust_sac
  - _self_
name: vessels_robust_sac_chain
init_from: ${paths.root}/results/policies/vessels_robust_sac/policy.safetensors
ship_dir: ${paths.root}/results/ablation/${name}   # ablation runs ship beside their committed provenance
total_timesteps: 250_000
env:
  maps:   # the narrow vessels drawn most
    R25_f12_s0: {weight: 1.5}
    R12_f10_s0: {weight: 2.5}
    R12_f10_s1: {weight: 2.5}
algo:
  learning_starts: 5_000
  ent_coef: auto_0.005
  her:
    held_share: 0.3
curriculum:
  t_s: 0.8
  t_d: 200
