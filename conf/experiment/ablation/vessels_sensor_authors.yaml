# @package _global_
# The sensor study (issue 20), the authors' sensor: experiment=vessels from scratch with 11^3
# voxels of 2.5 a (27.5 a), stopped after 40 min, the wall clock its sibling
# vessels_sensor_paper (30^3 voxels of 1 a, the paper's text) gets.
#   microbot-train experiment=ablation/vessels_sensor_authors
defaults:
  - /experiment/vessels
  - _self_
name: vessels_sensor_authors
ship_dir: ${paths.root}/results/ablation/${name}   # ablation runs ship beside their committed provenance
max_wall_clock_s: 2400   # 40 min, as vessels_sensor_paper
