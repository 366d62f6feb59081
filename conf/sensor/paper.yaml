# The paper's text: 30^3 voxels of 1 a (range 30 a = 15 µm).
_target_: microbot_rl.world.voxel_sensor.VoxelSensor
size: 30
voxel_width: 1.0
