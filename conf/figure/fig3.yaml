# @package _global_
# Fig. 3: lattice targets in an R50 vessel (A, B), the 500 a axis path (C-I), curved vessels
# (J-L), learned against the direct-steering and oracle baselines, on 5 maps per case; R25 and
# R50 at 10 % also with moving RBCs (world.rbc_motion switched on) on the same maps. Variants
# (the recovery rule, the previous policy) are conf/figure/fig3_variants.yaml.
# Cases are listed longest first, so a 2-worker sweep ends with short jobs on both workers.
defaults:
  - recovery: sensed   # params.recovery: conf/figure/recovery/sensed.yaml
  - oracle: path       # params.oracle: conf/figure/oracle/path.yaml
  - _self_
figure_name: fig3
figure_module: microbot_rl.experiments.fig3
params:
  n_robots: 20       # robots a map
  d_s: 15.0          # a, Algorithm 1 look-ahead where a case sets none
  lattice_steps: 200
  length: 500.0      # a, vessel length of the path cases
  path_steps: 1000   # control steps: success = the end within 4x the optimum (249)
  seed: 3000         # robot orientations and noise (map k uses seed + k)
  map_seeds: [3000, 3001, 3002, 3003, 3004]   # figure maps (3000-6999), never trained on
  end_tolerance: 3.0   # a: success = within this distance of the path's end
# d_s per vessel, chosen on validation maps (results/lookahead/metrics.csv: the highest success,
# ties within 0.02 broken by speed); free space keeps params.d_s = 15 (chosen there too).
_r12: &r12 {kind: path, radius: 12.0, rbc_fraction: 0.10, d_s: 13.0, map_seeds: [3001, 3002, 3003, 3004, 3005]}  # 3000 jams at 9.8 %
_r25: &r25 {kind: path, radius: 25.0, rbc_fraction: 0.10, d_s: 20.0}
_r50f5: &r50f5 {kind: path, radius: 50.0, rbc_fraction: 0.05, d_s: 30.0}
_r50f10: &r50f10 {kind: path, radius: 50.0, rbc_fraction: 0.10, d_s: 30.0}
_c5: &c5 {kind: curved, amplitude: 5.0, rbc_fraction: 0.10, d_s: 30.0}
_c15: &c15 {kind: curved, amplitude: 15.0, rbc_fraction: 0.10, d_s: 30.0}
cases:
  R50_f10_oracle: {<<: *r50f10, controller: oracle, n_robots: 8}
  R50_f5_oracle: {<<: *r50f5, controller: oracle, n_robots: 8}
  R25_f10_oracle: {<<: *r25, controller: oracle, n_robots: 8}
  curved_R1_5_oracle: {<<: *c5, controller: oracle, n_robots: 8}
  curved_R1_15_oracle: {<<: *c15, controller: oracle, n_robots: 8}
  R12_f10_oracle: {<<: *r12, controller: oracle, n_robots: 8}
  R50_f10_moving: {<<: *r50f10, rbc_motion: true}
  R25_f10_moving: {<<: *r25, rbc_motion: true}
  curved_R1_15: {<<: *c15}
  curved_R1_5: {<<: *c5}
  R12_f10: {<<: *r12}
  R25_f10: {<<: *r25}
  R50_f10: {<<: *r50f10}
  R50_f5: {<<: *r50f5}
  curved_R1_5_direct: {<<: *c5, controller: direct}
  curved_R1_15_direct: {<<: *c15, controller: direct}
  R12_f10_direct: {<<: *r12, controller: direct}
  R25_f10_direct: {<<: *r25, controller: direct}
  R50_f5_direct: {<<: *r50f5, controller: direct}
  R50_f10_direct: {<<: *r50f10, controller: direct}
  free: {kind: path, radius: null, rbc_fraction: 0.0}
  free_direct: {kind: path, radius: null, rbc_fraction: 0.0, controller: direct}
  lattice_centre: {kind: lattice, radius: 50.0, length: 100.0, rbc_fraction: 0.02, start: [0.0, 0.0, 50.0]}
  lattice_wall: {kind: lattice, radius: 50.0, length: 100.0, rbc_fraction: 0.02, start: [40.0, 0.0, 50.0]}
