# @package _global_
# Algorithm 1's look-ahead d_s per vessel, chosen on validation maps (seeds 2000-2999) with the
# figures' vessel policy: make lookahead -> results/lookahead/{metrics.csv,lookahead.png}.
defaults:
  - recovery: sensed
  - oracle: path
  - _self_
figure_name: lookahead
figure_module: microbot_rl.experiments.lookahead
params:
  n_robots: 10
  d_s: 15.0
  length: 500.0
  path_steps: 1000   # control steps (4x the optimum for 498 a)
  seed: 2000
  map_seeds: [2000, 2001, 2002]
  seed_band: validation      # validation maps only (world/spec.py SEED_BANDS)
  end_tolerance: 3.0
_r12: &r12 {kind: path, radius: 12.0, rbc_fraction: 0.10, map_seeds: [2001, 2004, 2005]}   # 2000, 2002, 2003 jam
_r25: &r25 {kind: path, radius: 25.0, rbc_fraction: 0.10}
_r50: &r50 {kind: path, radius: 50.0, rbc_fraction: 0.10}
_c5: &c5 {kind: curved, amplitude: 5.0, rbc_fraction: 0.10}
_c15: &c15 {kind: curved, amplitude: 15.0, rbc_fraction: 0.10}
_free: &free {kind: path, radius: null, rbc_fraction: 0.0}
cases:
  free_ds15: {<<: *free, d_s: 15.0}
  free_ds20: {<<: *free, d_s: 20.0}
  free_ds30: {<<: *free, d_s: 30.0}
  R12_ds13: {<<: *r12, d_s: 13.0}
  R12_ds20: {<<: *r12, d_s: 20.0}
  R12_ds30: {<<: *r12, d_s: 30.0}
  R25_ds13: {<<: *r25, d_s: 13.0}
  R25_ds20: {<<: *r25, d_s: 20.0}
  R25_ds30: {<<: *r25, d_s: 30.0}
  R50_ds13: {<<: *r50, d_s: 13.0}
  R50_ds20: {<<: *r50, d_s: 20.0}
  R50_ds30: {<<: *r50, d_s: 30.0}
  curved5_ds13: {<<: *c5, d_s: 13.0}
  curved5_ds20: {<<: *c5, d_s: 20.0}
  curved5_ds30: {<<: *c5, d_s: 30.0}
  curved15_ds13: {<<: *c15, d_s: 13.0}
  curved15_ds20: {<<: *c15, d_s: 20.0}
  curved15_ds30: {<<: *c15, d_s: 30.0}
