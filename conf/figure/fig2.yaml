# @package _global_
# Fig. 2: free-space policy maps, lattice targets, localisation, uniform flow along x.
figure_name: fig2
figure_module: microbot_rl.experiments.fig2
policy_dir: ${paths.root}/results/policies/freespace
params:
  steps: 200         # control steps (4 tau)
  seed: 3000
  map_extent: 30.0   # a
  map_points: 61
cases:
  maps: {kind: maps}
  lattice: {kind: lattice}
  localisation: {kind: localisation, repeats: 4}
  lattice_flow0.5: {kind: lattice, flow: 0.5}
  lattice_flow0.8: {kind: lattice, flow: 0.8}
  lattice_flow0.5_remap: {kind: lattice, flow: 0.5, remap: true}
  lattice_flow0.8_remap: {kind: lattice, flow: 0.8, remap: true}
