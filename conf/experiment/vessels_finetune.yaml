# @package _global_
# The vessel policy fine-tuned from the shipped free-space policy:
# microbot-train experiment=vessels_finetune
defaults:
  - vessels
name: vessels_finetune
init_from: ${paths.root}/results/policies/freespace/policy.safetensors
total_timesteps: 120_000
algo:
  learning_starts: 5_000
  noise:
    sigma_start: 0.3
    decay_steps: 60_000
curriculum:
  t_s: 0.6
  t_d: 400
