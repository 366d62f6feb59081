# @package _global_
# Fig. 5's measure for candidate policies (issue 20): the critic's V against the shortest-path
# V_est on Fig. 5's own states (its params and worlds, conf/figure/fig5.yaml), over all states
# and over those behind RBCs, without the embedding; Fig. 5's own outputs are not touched.
#   make fig5-candidates -> results/fig5_candidates/{metrics.csv,fig5_candidates.png}
# The ablation runs ship without weights: a case whose policy has none keeps its committed rows.
defaults:
  - fig5
  - _self_
figure_name: fig5_candidates
figure_module: microbot_rl.experiments.fig5_candidates
params:
  tsne: null           # no t-SNE: the table only
_R50: &R50 {kind: vessel, radius: 50.0, length: 100.0, rbc_fraction: 0.10, map_seeds: [3000, 3001, 3002, 3003, 3004]}
_robust: &robust ${paths.root}/results/policies/vessels_robust
_memory: &memory ${paths.root}/results/ablation/vessels_robust_memory
_memory_seed1: &memory_seed1 ${paths.root}/results/ablation/vessels_robust_memory_seed1
_memory_still: &memory_still ${paths.root}/results/policies/vessels_robust_memory_still
_memory_still_seed1: &memory_still_seed1 ${paths.root}/results/ablation/vessels_robust_memory_still_seed1
_critic: &critic ${paths.root}/results/ablation/vessels_robust_memory_still_critic
_more: &more ${paths.root}/results/ablation/vessels_robust_memory_still_more
_guided: &guided ${paths.root}/results/ablation/vessels_robust_memory_still_guided
candidate_cases:
  # the figure policy (its rows over all states are Fig. 5's), then the motion-memory runs
  # (the second seeds' R50 cases are still to run: add {<<: *R50, policy: ...} for each)
  vessels_robust_toy: {kind: toy, policy: *robust}
  vessels_robust_R50_f10: {<<: *R50, policy: *robust}
  vessels_robust_memory_toy: {kind: toy, policy: *memory}
  vessels_robust_memory_R50_f10: {<<: *R50, policy: *memory}
  vessels_robust_memory_seed1_toy: {kind: toy, policy: *memory_seed1}
  vessels_robust_memory_still_toy: {kind: toy, policy: *memory_still}
  vessels_robust_memory_still_R50_f10: {<<: *R50, policy: *memory_still}
  vessels_robust_memory_still_seed1_toy: {kind: toy, policy: *memory_still_seed1}
  # the asymmetric critic (it also reads a 21^3 cube) and its control at equal wall clock
  vessels_robust_memory_still_critic_toy: {kind: toy, policy: *critic}
  vessels_robust_memory_still_critic_R50_f10: {<<: *R50, policy: *critic}
  vessels_robust_memory_still_more_toy: {kind: toy, policy: *more}
  vessels_robust_memory_still_more_R50_f10: {<<: *R50, policy: *more}
  # guided exploration (the sensed recovery rule as a teacher in training), at equal wall clock
  vessels_robust_memory_still_guided_toy: {kind: toy, policy: *guided}
  vessels_robust_memory_still_guided_R50_f10: {<<: *R50, policy: *guided}
cases: ${candidate_cases}   # replaces Fig. 5's own cases
