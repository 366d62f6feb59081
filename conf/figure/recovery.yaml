# @package _global_
# The recovery rule on top of Algorithm 1, chosen on validation maps (seeds 2000-2999) with
# the figures' vessel policy: make recovery -> results/recovery/{metrics.csv,recovery.png}.
# Rules: none (plain Algorithm 1); random (a random free point 10 a away, the first rule);
# sensed (a route planned on the free space within the sensor's reach); each with the stall
# window of 30 or 15 control steps. The chosen rule is params.recovery of the figure configs.
defaults:
  - recovery: random   # the first rule (random, 30 steps); each case sets its own mode and window
  - oracle: path
  - _self_
figure_name: recovery
figure_module: microbot_rl.experiments.recovery
params:
  n_robots: 20
  d_s: 15.0
  length: 500.0
  path_steps: 1000   # control steps (4x the optimum for 498 a)
  seed: 2000
  map_seeds: [2000, 2001, 2002, 2003, 2004]
  seed_band: validation      # validation maps only (world/spec.py SEED_BANDS)
  end_tolerance: 3.0
# d_s per vessel as the figures use it (results/lookahead/metrics.csv).
_r12: &r12 {kind: path, radius: 12.0, rbc_fraction: 0.10, d_s: 13.0, map_seeds: [2001, 2004, 2005, 2006, 2008, 2010, 2011, 2012]}  # the others jam
_r25: &r25 {kind: path, radius: 25.0, rbc_fraction: 0.10, d_s: 20.0}
_r50: &r50 {kind: path, radius: 50.0, rbc_fraction: 0.10, d_s: 30.0}
_c15: &c15 {kind: curved, amplitude: 15.0, rbc_fraction: 0.10, d_s: 30.0}
_random30: &random30 {mode: random, window: 30}
_random15: &random15 {mode: random, window: 15}
_sensed30: &sensed30 {mode: sensed, window: 30}
_sensed15: &sensed15 {mode: sensed, window: 15}
cases:
  R12_none: {<<: *r12}
  R12_random30: {<<: *r12, recovery: *random30}
  R12_random15: {<<: *r12, recovery: *random15}
  R12_sensed30: {<<: *r12, recovery: *sensed30}
  R12_sensed15: {<<: *r12, recovery: *sensed15}
  R25_none: {<<: *r25}
  R25_random30: {<<: *r25, recovery: *random30}
  R25_random15: {<<: *r25, recovery: *random15}
  R25_sensed30: {<<: *r25, recovery: *sensed30}
  R25_sensed15: {<<: *r25, recovery: *sensed15}
  R50_none: {<<: *r50}
  R50_random30: {<<: *r50, recovery: *random30}
  R50_random15: {<<: *r50, recovery: *random15}
  R50_sensed30: {<<: *r50, recovery: *sensed30}
  R50_sensed15: {<<: *r50, recovery: *sensed15}
  curved15_none: {<<: *c15}
  curved15_random30: {<<: *c15, recovery: *random30}
  curved15_random15: {<<: *c15, recovery: *random15}
  curved15_sensed30: {<<: *c15, recovery: *sensed30}
  curved15_sensed15: {<<: *c15, recovery: *sensed15}
