# The authors' code and supplement: 11^3 voxels of 2.5 a (range 27.5 a = 13.75 µm).
_target_: microbot_rl.world.voxel_sensor.VoxelSensor
size: 11
voxel_width: 2.5
