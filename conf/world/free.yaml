# Free space: no walls, no RBCs. extent (a) only bounds where random starts are drawn.
_target_: microbot_rl.world.spec.WorldSpec
vessel:
  _target_: microbot_rl.world.vessel.FreeSpace
  extent: 100.0
rbc_fraction: 0.0
seed: 0
grid_fine: 0.5
placement_voxel: 0.4
placement: sequential
