# @package env.maps
# The network training mixture (experiment=vessels_network): seeded bifurcating trees
# (microbot_rl/world/network.py, conf/world/network.yaml) at hematocrit 0, 10 and 20 % (packed
# where sequential placement cannot reach it), each in its Hagen-Poiseuille flow
# (conf/world/flow/poiseuille.yaml) of mean parent speed 1 v_sp, scaled per episode by
# env.flow_scale; and straight and curved vessels of the robust mixture (conf/env/maps/robust.yaml,
# no flow) so the policy keeps them. Keyed by name: world (training tree and placement seeds
# < 1000), weight (relative frequency) and flow (the map's own world.flow keys).
net2_R25_f0_t1:
  world: {_target_: microbot_rl.world.network.network_world, network: {generations: 2, root_radius: 25.0, min_radius: 12.0, root_length: 60.0, seed: 1}, rbc_fraction: 0.0, seed: 0, grid_fine: 1.0}
  flow: {kind: poiseuille, mean_speed: 1.0}
  weight: 1
net2_R25_f10_t2:
  world: {_target_: microbot_rl.world.network.network_world, network: {generations: 2, root_radius: 25.0, min_radius: 12.0, root_length: 60.0, seed: 2}, rbc_fraction: 0.10, seed: 0, grid_fine: 1.0}
  flow: {kind: poiseuille, mean_speed: 1.0}
  weight: 1
net2_R25_f20_t3:
  world: {_target_: microbot_rl.world.network.network_world, network: {generations: 2, root_radius: 25.0, min_radius: 12.0, root_length: 60.0, seed: 3}, rbc_fraction: 0.20, seed: 0, grid_fine: 1.0, placement: packed}
  flow: {kind: poiseuille, mean_speed: 1.0}
  weight: 1.5
net2_R50_f10_t6:
  world: {_target_: microbot_rl.world.network.network_world, network: {generations: 2, root_radius: 50.0, min_radius: 12.0, root_length: 100.0, seed: 6}, rbc_fraction: 0.10, seed: 2, grid_fine: 1.0}
  flow: {kind: poiseuille, mean_speed: 1.0}
  weight: 1
net3_R40_f0_t4:
  world: {_target_: microbot_rl.world.network.network_world, network: {generations: 3, root_radius: 40.0, min_radius: 12.0, root_length: 80.0, seed: 4}, rbc_fraction: 0.0, seed: 0, grid_fine: 1.0}
  flow: {kind: poiseuille, mean_speed: 1.0}
  weight: 1
net3_R25_f20_t5:
  world: {_target_: microbot_rl.world.network.network_world, network: {generations: 3, root_radius: 25.0, min_radius: 12.0, root_length: 60.0, seed: 5}, rbc_fraction: 0.20, seed: 1, grid_fine: 1.0, placement: packed}
  flow: {kind: poiseuille, mean_speed: 1.0}
  weight: 1.5
R50_f10_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 50, length: 100}, rbc_fraction: 0.10, seed: 0}
  weight: 1
R25_f10_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 25, length: 100}, rbc_fraction: 0.10, seed: 0}
  weight: 1
R12_f10_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 12, length: 200}, rbc_fraction: 0.10, seed: 0}
  weight: 1
curved15_f10_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.CurvedVessel, amplitude: 15.0, length: 500.0}, rbc_fraction: 0.10, seed: 0}
  weight: 1
