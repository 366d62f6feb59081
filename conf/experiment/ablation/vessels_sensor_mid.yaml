# @package _global_
# The sensor study (issue 20), between the two: experiment=vessels from scratch with 19^3 voxels
# of 1.5 a (28.5 a), stopped after the 40 min its siblings vessels_sensor_authors (11^3 of 2.5 a)
# and vessels_sensor_paper (30^3 of 1 a) get.
#   microbot-train experiment=ablation/vessels_sensor_mid
defaults:
  - /experiment/ablation/vessels_sensor_authors
  - _self_
name: vessels_sensor_mid
sensor:
  size: 19
  voxel_width: 1.5
