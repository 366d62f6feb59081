# @package _global_
# Fig. S5: the free-space policy in a uniform flow of 0.2, 0.5, 0.8 v_sp along x and along the
# diagonal (1, 1, 1) / sqrt(3), remapped (control/flow.py FlowRemapped) against plain;
# 26 lattice targets, several noise repeats. Fig. 2E-F keep the flow along x.
figure_name: figS5
figure_module: microbot_rl.experiments.figS5
policy_dir: ${paths.root}/results/policies/freespace
params:
  steps: 300         # control steps: against a 0.8 v_sp flow 30 a take >= 75 (52 a: 130)
  repeats: 3         # independent noise copies of the 26-target lattice (the CI's replicates)
  seed: 3000
  arrival_threshold: 2.0   # a, inf-norm (the test threshold)
_x: &x {direction: [1.0, 0.0, 0.0]}
_d: &d {direction: [1.0, 1.0, 1.0]}
cases:
  still: {flow: 0.0}
  x_0.2: {<<: *x, flow: 0.2}
  x_0.2_remap: {<<: *x, flow: 0.2, remap: true}
  x_0.5: {<<: *x, flow: 0.5}
  x_0.5_remap: {<<: *x, flow: 0.5, remap: true}
  x_0.8: {<<: *x, flow: 0.8}
  x_0.8_remap: {<<: *x, flow: 0.8, remap: true}
  diag_0.2: {<<: *d, flow: 0.2}
  diag_0.2_remap: {<<: *d, flow: 0.2, remap: true}
  diag_0.5: {<<: *d, flow: 0.5}
  diag_0.5_remap: {<<: *d, flow: 0.5, remap: true}
  diag_0.8: {<<: *d, flow: 0.8}
  diag_0.8_remap: {<<: *d, flow: 0.8, remap: true}
