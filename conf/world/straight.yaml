# Straight vessel along z: radius R in {12, 25, 50} a (diameters 12, 25, 50 µm), length H (a).
_target_: microbot_rl.world.spec.WorldSpec
vessel:
  _target_: microbot_rl.world.vessel.StraightVessel
  radius: 50.0
  length: 100.0
rbc_fraction: 0.1      # RBC volume / lumen volume: sequential <= 0.25 (jams near 0.15 in R50), packed <= 0.30
seed: 0                # placement seed: training < 1000, validation 2000-2999, figures 3000-6999
grid_fine: 0.5         # a; query grid (speed/memory only, never changes an answer)
placement_voxel: 0.4   # a; occupancy grid used to keep RBCs apart
placement: sequential  # sequential (random sequential addition, every published map) | packed (grown: hematocrit)
