# @package _global_
# The network figure (beyond the paper): delivery to a site in a leaf branch of held-out
# Murray-law trees, downstream (root inlet -> site, with the flow) and upstream (site -> root
# inlet, against it), at mean flow 0-1 v_sp in the root vessel and 0, 10, 20 % hematocrit;
# learned (Algorithm 1 along the graph route, each policy of params.learned_policies; a missing
# one is skipped with a warning) against direct steering and the oracle route, every time over
# the time-optimal reference. Docs: docs/networks.md#the-network-figure.
# Cases are listed longest first (2-worker sweeps): the oracle plans, the learned ones sense.
defaults:
  - oracle: network    # params.oracle: conf/figure/oracle/network.yaml
  - _self_
figure_name: fig_network
figure_module: microbot_rl.experiments.fig_network
params:
  # 3 generations from 25 a: Murray's law (r_child = r_parent / 2^(1/3)) reaches the 12 a floor at
  # the third (25 -> 19.8 -> 15.7 -> 12.5 a), 15 edges, 8 leaves; lengths 40, 32, 26, 20 a keep
  # the lumen near 2.7e5 a^3 so packing 20 % and the time-optimal grids stay cheap.
  tree: {generations: 3, root_radius: 25.0, min_radius: 12.0, root_length: 40.0, length_ratio: 0.8,
         branching_angle: 40.0, plane_rotation: 90.0, angle_jitter: 5.0, length_jitter: 0.1}
  map_seeds: [3000, 3001, 3002, 3003, 3004]   # figure maps (3000-6999): each the tree's seed and its RBCs'
  grid_fine: 1.0       # a, the scene's query grid (as VesselNetworkNav-v0's)
  mean_flows: [0.0, 0.25, 0.5, 1.0]   # mean flow in the root vessel, units of v_sp
  target_s: 0.7        # the site's arc fraction along its leaf edge
  start_offset: 2.0    # a into the root edge: the inlet end of both deliveries
  n_robots: 20         # robots a network, flow and direction
  d_s: 10.0            # a, Algorithm 1 look-ahead (Fig. 3's R12/R25 choices lie at 13-20 a)
  max_steps: 400       # control steps (800 a at v_sp; the routes are ~110 a)
  end_tolerance: 3.0   # a: success = within this distance of the goal
  seed: 3000           # robot orientations and noise (network k uses seed + k), the same for every controller
  reference_resolution: 1.0   # a, the time-optimal grid
  reference_reach: null   # its stencil; null: 26 neighbours, 98 directions where the flow exceeds sqrt(2) v_sp (root axis at 1 v_sp: 2 v_sp)
  reference_dir: ${paths.scene_dir}/time_optimal   # cache of the time-optimal references
  policy_root: ${paths.root}/results/policies
  learned_policies:    # name -> directory under policy_root; the first is the phase diagram's
    zero_shot: vessels_robust_memory_still   # the figure policy of Figs. 3, 4 (motion memory), zero-shot
    no_memory: vessels_robust    # its parent without motion memory, zero-shot: does memory help against flow?
    network: vessels_network     # vessels_robust fine-tuned in networks with flow (experiment=vessels_network)
  example: {mean_flow: 0.5, direction: downstream}   # the delivery the movie and the 3-D view replay
_h0: &h0 {rbc_fraction: 0.0}
_h10: &h10 {rbc_fraction: 0.10, placement: packed}   # sequential addition jams near 10 % in the 12.5 a leaves
_h20: &h20 {rbc_fraction: 0.20, placement: packed}
cases:
  oracle_h20: {<<: *h20, controller: oracle}
  learned_h20: {<<: *h20, remap: true}
  network_h20: {<<: *h20, learned: network}   # trained in the flow: no remap, as trained
  nomemory_h20: {<<: *h20, remap: true, learned: no_memory}
  oracle_h10: {<<: *h10, controller: oracle}
  learned_h10: {<<: *h10, remap: true}
  network_h10: {<<: *h10, learned: network}   # trained in the flow: no remap, as trained
  nomemory_h10: {<<: *h10, remap: true, learned: no_memory}
  direct_h20: {<<: *h20, controller: direct}
  oracle_h0: {<<: *h0, controller: oracle}
  learned_h0: {<<: *h0, remap: true}
  network_h0: {<<: *h0, learned: network}   # trained in the flow: no remap, as trained
  nomemory_h0: {<<: *h0, remap: true, learned: no_memory}
  direct_h10: {<<: *h10, controller: direct}
  direct_h0: {<<: *h0, controller: direct}
