# @package _global_
# The critic where robots are held behind cells (issue 8): on the low-level table's own
# episodes (make eval-lowlevel: test maps 4001-4005, seed 4000, 10-25 a, noise on), the
# learned value V = Q(s, mu(s)) of states before arrival against the return G the policy then
# collected; held = less than min_progress a closer to the target in the last window steps.
#   make held -> results/held/{metrics.csv,held.png}
figure_name: held
figure_module: microbot_rl.experiments.held
params:
  n_episodes: 200      # per map, as make eval-lowlevel
  distance: [10.0, 25.0]
  max_steps: 200       # control steps
  seed: 4000           # map k: seed + k (make eval-lowlevel's episodes)
  window: 20           # control steps looked back for progress
  min_progress: 2.0    # a: one step's length; less progress than this in the window = held
  stride: 5            # control steps between sampled states
_robust: &robust ${paths.root}/results/policies/vessels_robust
cases:
  R50_f10: {policy: *robust, radius: 50.0}
  R12_f10: {policy: *robust, radius: 12.0}
  # the chain link (its control) and the candidates trained against the held tail
  R50_f10_chain: {policy: "${paths.root}/results/ablation/vessels_robust_chain", radius: 50.0}
  R50_f10_path: {policy: "${paths.root}/results/ablation/vessels_robust_path", radius: 50.0}
  R50_f10_hard: {policy: "${paths.root}/results/ablation/vessels_robust_hard", radius: 50.0}
  # the chain links with n-step targets (3 steps) and with held transitions replayed more
  R50_f10_nstep3: {policy: "${paths.root}/results/ablation/vessels_robust_nstep3", radius: 50.0}
  R50_f10_heldreplay: {policy: "${paths.root}/results/ablation/vessels_robust_heldreplay", radius: 50.0}
  # more held replay (0.5, from vessels_robust_heldreplay) and the SAC run continued
  R50_f10_heldreplay2: {policy: "${paths.root}/results/ablation/vessels_robust_heldreplay2", radius: 50.0}
  R50_f10_sac_chain: {policy: "${paths.root}/results/ablation/vessels_robust_sac_chain", radius: 50.0}
  # issue 20: the motion-memory runs (env.history = 4), valued on the history each state read
  R50_f10_memory: {policy: "${paths.root}/results/ablation/vessels_robust_memory", radius: 50.0}
  R50_f10_memory_seed1: {policy: "${paths.root}/results/ablation/vessels_robust_memory_seed1", radius: 50.0}
  R50_f10_memory_still: {policy: "${paths.root}/results/policies/vessels_robust_memory_still", radius: 50.0}
  R50_f10_memory_still_seed1: {policy: "${paths.root}/results/ablation/vessels_robust_memory_still_seed1", radius: 50.0}
