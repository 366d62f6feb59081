# Curved vessel (paper Fig. 3J-L): axis y_c = R1 cos(k1 z), radius R(z) = R0 cos(k2 z) + R_avg.
_target_: microbot_rl.world.spec.WorldSpec
vessel:
  _target_: microbot_rl.world.vessel.CurvedVessel
  amplitude: 5.0          # R1 (a), 5 or 15 in the paper
  k_axis: 0.05            # k1 (1/a)
  radius_amplitude: 10.0  # R0 (a)
  k_radius: 0.02          # k2 (1/a)
  mean_radius: 25.0       # R_avg (a)
  length: 500.0           # L (a)
rbc_fraction: 0.1
seed: 0
grid_fine: 0.5
placement_voxel: 0.4
placement: sequential
