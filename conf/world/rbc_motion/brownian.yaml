# world.rbc_motion: red blood cells in Brownian motion (Monte Carlo moves that keep them apart,
# inside the lumen and off the robots); each episode or rollout starts from the placed map.
defaults:
  - still
  - _self_
enabled: true
