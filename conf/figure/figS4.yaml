# @package _global_
# Fig. S4: the free-space policy (trained at R = v_sp / w_max = 1 a) at R = 1, 2, 4 a, with the
# turning rescaling (control/turning.py) and plain; 26 lattice targets, several noise repeats.
figure_name: figS4
figure_module: microbot_rl.experiments.figS4
policy_dir: ${paths.root}/results/policies/freespace
params:
  steps: 200               # control steps (4 tau), as Fig. 2C
  repeats: 3               # independent noise copies of the 26-target lattice (the CI's replicates)
  seed: 3000
  arrival_threshold: 2.0   # a, inf-norm (the test threshold); also reported at 2 R
cases:
  R1: {turning_radius: 1.0}
  R2: {turning_radius: 2.0}
  R4: {turning_radius: 4.0}
  R2_plain: {turning_radius: 2.0, rescale: false}
  R4_plain: {turning_radius: 4.0, rescale: false}
