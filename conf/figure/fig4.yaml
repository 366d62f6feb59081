# @package _global_
# Fig. 4: patrol of the R = 50 vessel along Eq. 2 at 0, 5, 10 % RBCs, on 5 maps per fraction;
# learned against the direct-steering and oracle baselines.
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
  oracle: {lookahead: 3.0, corridor: 3.0, resolution: 1.0, clearance: 2.0, waypoint_spacing: 10.0}
cases:
  f0_learned: {rbc_fraction: 0.0, controller: learned}
  f5_learned: {rbc_fraction: 0.05, controller: learned}
  f10_learned: {rbc_fraction: 0.10, controller: learned}
  f0_direct: {rbc_fraction: 0.0, controller: direct}
  f5_direct: {rbc_fraction: 0.05, controller: direct}
  f10_direct: {rbc_fraction: 0.10, controller: direct}
  f0_oracle: {rbc_fraction: 0.0, controller: oracle}
  f5_oracle: {rbc_fraction: 0.05, controller: oracle}
  f10_oracle: {rbc_fraction: 0.10, controller: oracle}
