# world.flow: Hagen-Poiseuille flow, u(r) = 2 U (1 - r^2/R^2) along the straight vessel's axis (z),
# or along each piece of a network (flow solved over the graph); robots are advected by it and
# turn with half its vorticity. physics.flow must then be zero.
defaults:
  - uniform
  - _self_
kind: poiseuille
mean_speed: 0.5       # U, units of v_sp: the vessel's mean speed (a network: each inlet vessel's)
