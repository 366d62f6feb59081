# @package _global_
# Algorithm 1's look-ahead d_s for the patrol (Fig. 4), chosen on validation maps (seeds
# 2000-2999): the highest elevation speed ratio whose mean DTW deviation stays within the
# bound (4.5 / 5.5 / 6.5 a at 0 / 5 / 10 %). make lookahead -> results/lookahead_patrol/.
defaults:
  - recovery: sensed
  - oracle: patrol
  - _self_
figure_name: lookahead_patrol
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
  seed: 2000         # robot orientations and noise (map k uses seed + k)
  map_seeds: [2000, 2001, 2002]   # validation maps
  seed_band: validation            # validation maps only (world/spec.py SEED_BANDS)
  end_tolerance: 3.0   # a
cases:
  f0_ds8: {rbc_fraction: 0.0, d_s: 8.0}
  f0_ds10: {rbc_fraction: 0.0, d_s: 10.0}
  f0_ds15: {rbc_fraction: 0.0, d_s: 15.0}
  f5_ds8: {rbc_fraction: 0.05, d_s: 8.0}
  f5_ds10: {rbc_fraction: 0.05, d_s: 10.0}
  f5_ds15: {rbc_fraction: 0.05, d_s: 15.0}
  f10_ds8: {rbc_fraction: 0.10, d_s: 8.0}
  f10_ds10: {rbc_fraction: 0.10, d_s: 10.0}
  f10_ds15: {rbc_fraction: 0.10, d_s: 15.0}
