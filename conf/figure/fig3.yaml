# @package _global_
# Fig. 3: lattice targets in an R50 vessel (A, B), the 500 a axis path (C-I), curved vessels (J-L).
figure_name: fig3
figure_module: microbot_rl.experiments.fig3
params:
  n_robots: 20
  d_s: 15.0          # a: authors' code for R50 (20 for R12, 30 for R25, 13 curved: set per case)
  lattice_steps: 200
  path_steps: 600    # control steps; the optimum for 498 a is 249
  seed: 3000
  scene_seed: 3000   # maps never used in training
cases:
  lattice_centre: {kind: lattice, radius: 50.0, length: 100.0, rbc_fraction: 0.02, start: [0.0, 0.0, 50.0], controller: learned}
  lattice_wall: {kind: lattice, radius: 50.0, length: 100.0, rbc_fraction: 0.02, start: [40.0, 0.0, 50.0], controller: learned}
  free: {kind: path, radius: null, length: 500.0, rbc_fraction: 0.0, controller: learned}
  R12_f10: {kind: path, radius: 12.0, length: 500.0, rbc_fraction: 0.10, d_s: 20.0, controller: learned, scene_seed: 3001}  # 3000 jams at 9.8 %
  R25_f10: {kind: path, radius: 25.0, length: 500.0, rbc_fraction: 0.10, d_s: 30.0, controller: learned}
  R50_f5: {kind: path, radius: 50.0, length: 500.0, rbc_fraction: 0.05, controller: learned}
  R50_f10: {kind: path, radius: 50.0, length: 500.0, rbc_fraction: 0.10, controller: learned}
  curved_R1_5: {kind: curved, amplitude: 5.0, length: 500.0, rbc_fraction: 0.10, d_s: 13.0, controller: learned}
  curved_R1_15: {kind: curved, amplitude: 15.0, length: 500.0, rbc_fraction: 0.10, d_s: 13.0, controller: learned}
  R50_f10_direct: {kind: path, radius: 50.0, length: 500.0, rbc_fraction: 0.10, controller: direct}
  R25_f10_direct: {kind: path, radius: 25.0, length: 500.0, rbc_fraction: 0.10, d_s: 30.0, controller: direct}
  R50_f10_oracle: {kind: path, radius: 50.0, length: 500.0, rbc_fraction: 0.10, controller: oracle, n_robots: 4}
  R25_f10_oracle: {kind: path, radius: 25.0, length: 500.0, rbc_fraction: 0.10, d_s: 30.0, controller: oracle, n_robots: 4}
