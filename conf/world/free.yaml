# Free space: no walls, no RBCs. extent (a) only bounds where random starts are drawn.
_target_: microbot_rl.world.make_scene
vessel:
  _target_: microbot_rl.vessel.FreeSpace
  extent: 100.0
rbc_fraction: 0.0
seed: 0
scene_dir: null
grid_fine: 0.5
placement_voxel: 0.4
