# @package _global_
# Fig. S6: Algorithm 1 with the vessel policy along the axis of an R50 vessel with RBCs (5 and
# 10 %) in a uniform flow of 0.2 and 0.5 v_sp along the axis (against the path) and across it,
# remapped (control/flow.py FlowRemapped) against plain, on 5 figure maps per case.
defaults:
  - recovery: sensed   # unused: no recovery cases
  - oracle: path       # unused: learned cases only
  - _self_
figure_name: figS6
figure_module: microbot_rl.experiments.figS6
params:
  n_robots: 10       # robots a map
  d_s: 30.0          # a, Algorithm 1 look-ahead: Fig. 3's choice for R50 (results/lookahead)
  length: 200.0      # a: a 198 a path (Fig. 3 uses 500 a; shorter to fit the time budget)
  path_steps: 800    # control steps: 4x the slowest optimum (0.5 v_sp against the path: 198)
  seed: 3000         # robot orientations and noise (map k uses seed + k)
  map_seeds: [3000, 3001, 3002, 3003, 3004]   # figure maps (3000-6999), never trained on
  end_tolerance: 3.0   # a: success = within this distance of the path's end
_f5: &f5 {kind: path, radius: 50.0, rbc_fraction: 0.05}
_f10: &f10 {kind: path, radius: 50.0, rbc_fraction: 0.10}
cases:
  f5_still: {<<: *f5}
  f5_axis0.2: {<<: *f5, flow: [0.0, 0.0, -0.2]}
  f5_axis0.2_remap: {<<: *f5, flow: [0.0, 0.0, -0.2], remap: true}
  f5_axis0.5: {<<: *f5, flow: [0.0, 0.0, -0.5]}
  f5_axis0.5_remap: {<<: *f5, flow: [0.0, 0.0, -0.5], remap: true}
  f5_across0.2: {<<: *f5, flow: [0.2, 0.0, 0.0]}
  f5_across0.2_remap: {<<: *f5, flow: [0.2, 0.0, 0.0], remap: true}
  f5_across0.5: {<<: *f5, flow: [0.5, 0.0, 0.0]}
  f5_across0.5_remap: {<<: *f5, flow: [0.5, 0.0, 0.0], remap: true}
  f10_still: {<<: *f10}
  f10_axis0.2: {<<: *f10, flow: [0.0, 0.0, -0.2]}
  f10_axis0.2_remap: {<<: *f10, flow: [0.0, 0.0, -0.2], remap: true}
  f10_axis0.5: {<<: *f10, flow: [0.0, 0.0, -0.5]}
  f10_axis0.5_remap: {<<: *f10, flow: [0.0, 0.0, -0.5], remap: true}
  f10_across0.2: {<<: *f10, flow: [0.2, 0.0, 0.0]}
  f10_across0.2_remap: {<<: *f10, flow: [0.2, 0.0, 0.0], remap: true}
  f10_across0.5: {<<: *f10, flow: [0.5, 0.0, 0.0]}
  f10_across0.5_remap: {<<: *f10, flow: [0.5, 0.0, 0.0], remap: true}
