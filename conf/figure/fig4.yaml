# @package _global_
# Fig. 4: patrol of the R = 50 vessel along Eq. 2 at 0, 5, 10 % RBCs, on 5 maps per fraction;
# learned against the direct-steering and oracle baselines; 10 % also with moving RBCs
# (world.rbc_motion switched on) on the same maps. Variants (the recovery rule, the previous
# policy) are conf/figure/fig4_variants.yaml. Cases are listed longest first (2-worker sweeps).
defaults:
  - recovery: sensed   # params.recovery: conf/figure/recovery/sensed.yaml
  - oracle: patrol     # params.oracle: conf/figure/oracle/patrol.yaml
  - _self_
figure_name: fig4
figure_module: microbot_rl.experiments.fig4
params:
  radius: 50.0
  length: 100.0      # a; the path rises from z = 1 to 99 (path length 5400 a)
  r0: 45.0
  k1: 5.0
  k2: 5.0
  k3: 7.0
  d_s: 15.0          # a, Algorithm 1 look-ahead (chosen on validation maps; paper text: 20)
  n_robots: 8        # robots a map
  max_steps: 4500    # control steps (optimal: 2700)
  seed: 3000         # robot orientations and noise (map k uses seed + k)
  map_seeds: [3000, 3001, 3002, 3003, 3004]   # figure maps (3000-6999), never trained on
  end_tolerance: 3.0   # a
# d_s per fraction, chosen on validation maps (results/lookahead_patrol/metrics.csv): the highest
# elevation ratio whose mean deviation keeps within 4.5 / 5.5 / 6.5 a at 0 / 5 / 10 %.
_f0: &f0 {rbc_fraction: 0.0, d_s: 10.0}
_f5: &f5 {rbc_fraction: 0.05, d_s: 10.0}
_f10: &f10 {rbc_fraction: 0.10, d_s: 15.0}
cases:
  f10_oracle: {<<: *f10, controller: oracle}
  f10_moving: {<<: *f10, rbc_motion: true}
  f10_learned: {<<: *f10}
  f5_learned: {<<: *f5}
  f5_oracle: {<<: *f5, controller: oracle}
  f0_learned: {<<: *f0}
  f10_direct: {<<: *f10, controller: direct}
  f5_direct: {<<: *f5, controller: direct}
  f0_oracle: {<<: *f0, controller: oracle}
  f0_direct: {<<: *f0, controller: direct}
