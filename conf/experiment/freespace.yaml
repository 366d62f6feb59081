# @package _global_
# The shipped free-space policy: microbot-train experiment=freespace
defaults:
  - override /env: freespace
name: freespace
total_timesteps: 200_000
curriculum:
  t_d: 600   # episodes; 2000 episodes of 100 steps reach D = 0.97 S_m
