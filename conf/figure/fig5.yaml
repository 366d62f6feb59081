# @package _global_
# Fig. 5: what the critic of the vessel policy learned. t-SNE of its last hidden layer over
# sampled states of a toy environment, coloured by V(s) = Q(s, mu(s)) and by the shortest-path
# estimate V_est = gamma^(l_s / (v_sp t_c)); V against V_est with Spearman and Pearson
# correlations; the same correlations on placed figure maps.
figure_name: fig5
figure_module: microbot_rl.experiments.fig5
# The memoryless critic, as the paper's: Fig. 5 samples states without a past, where the figure
# policy's motion memory would read an empty history (its own rows: make fig5-candidates).
policy_dir: ${paths.root}/results/policies/vessels_robust
params:
  seed: 3000           # state positions, headings, t-SNE and bootstrap (map k of a vessel case: seed + k)
  n_states: 2000       # free states (r, p) a world
  sample_radius: 27.0  # a: states in the ball of this radius around the target; <= 27.5 a, the
                       # reach of the network's robot-frame target input (beyond it V cannot see distance)
  n_orientations: 16   # headings per position for the best-heading V (max over them)
  n_bootstrap: 2000    # resamples of the toy's bootstrap intervals
  detour_min: 2.0      # a: a state is "behind RBCs" if its path is longer than without them by this (one control step)
  grid: {resolution: 0.5, margin: 6.0, hard_margin: 0.5}   # a: Dijkstra grid (the oracle's), over the ball + margin
  tsne: {perplexity: 30.0, max_iter: 1000}
  # The paper's toy environment (Fig. 5A shows a target and a few RBCs; positions not given):
  # one target in free space and five RBCs of the training range (s in [1.5, 2]) placed by
  # hand in the plane z = 0 and off it, so that the straight line to the target is blocked by
  # one cell from -x, by two stacked cells from -y, and free from +x+y and from +y.
  toy:
    target: [0.0, 0.0, 0.0]
    rbcs:              # centre (a), symmetry axis, scale s (diameter 8 s a); none may overlap
      - {centre: [-10.0, 0.0, 0.0], axis: [1.0, 0.0, 0.0], scale: 1.9}
      - {centre: [0.0, -10.0, 0.0], axis: [0.0, 1.0, 0.0], scale: 1.6}
      - {centre: [0.0, -18.0, 0.0], axis: [0.0, 1.0, 0.0], scale: 1.6}
      - {centre: [14.0, -13.0, 9.0], axis: [1.0, 1.0, 0.5], scale: 1.8}
      - {centre: [-10.0, 14.0, -12.0], axis: [0.3, 1.0, 1.0], scale: 1.6}
    configurations:    # the paper's 1-5, each facing the target
      - {label: close, position: [3.0, 2.0, 0.0]}
      - {label: blocked by one RBC, position: [-14.0, 0.0, 0.0]}
      - {label: far and free, position: [18.0, 18.0, 0.0]}
      - {label: blocked by two RBCs, position: [0.0, -22.0, 0.0]}
      - {label: far and free again, position: [0.0, 26.0, 0.0]}
cases:
  toy: {kind: toy}
  R50_f10: {kind: vessel, radius: 50.0, length: 100.0, rbc_fraction: 0.10, map_seeds: [3000, 3001, 3002, 3003, 3004]}
