# @package _global_
# The sensor study (issue 20), the paper's sensor: experiment=vessels from scratch with 30^3
# voxels of 1 a (30 a, the paper's text), stopped after the 40 min vessels_sensor_authors
# (11^3 voxels of 2.5 a, the authors' code) gets.
#   microbot-train experiment=ablation/vessels_sensor_paper
defaults:
  - /experiment/ablation/vessels_sensor_authors
  - override /sensor: paper
  - _self_
name: vessels_sensor_paper
