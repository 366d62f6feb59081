# @package _global_
# The next link after vessels_robust_heldreplay (issue 8): its weights, a fresh buffer, and
# half of each batch from held transitions (algo.her.held_share 0.5 instead of 0.3). Held
# replay was the first change to move make held's tail (held share 0.15 -> 0.05, optimism
# 34 -> 11), so this asks whether more of it moves the step ratio's tail too. Everything
# else is the chain link's (lr 1e-4, sigma 0.2 -> 0.05, 81 min); its parent is its control.
#   microbot-train experiment=ablation/vessels_robust_heldreplay2
defaults:
  - /experiment/ablation/vessels_robust_heldreplay
  - _self_
name: vessels_robust_heldreplay2
init_from: ${paths.root}/results/ablation/vessels_robust_heldreplay/policy.safetensors   # train its parent first
total_timesteps: 250_000
algo:
  her:
    held_share: 0.5
