# @package env.maps
# The robust training mixture (experiment=vessels_robust and its links): the authors' vessels
# and the hard ones (R12, curved R1 = 5 and 15, R50 at the 14 % placement ceiling), keyed by
# name: world (a world spec, training seeds < 1000) and weight (relative frequency). The hard
# vessels are drawn about twice as often as the wide ones; a child config changes a weight by
# name (env.maps.R12_f10_s0.weight: 2.5) or adds a map by a new name.
R50_f0_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 50, length: 100}, rbc_fraction: 0.0, seed: 0}
  weight: 0.5
R50_f5_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 50, length: 100}, rbc_fraction: 0.05, seed: 0}
  weight: 0.5
R50_f10_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 50, length: 100}, rbc_fraction: 0.10, seed: 0}
  weight: 1
R50_f10_s1:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 50, length: 100}, rbc_fraction: 0.10, seed: 1}
  weight: 1
R50_f14_s1:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 50, length: 100}, rbc_fraction: 0.14, seed: 1}
  weight: 1
R25_f10_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 25, length: 100}, rbc_fraction: 0.10, seed: 0}
  weight: 1
R25_f12_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 25, length: 100}, rbc_fraction: 0.12, seed: 0}
  weight: 1
R12_f10_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 12, length: 200}, rbc_fraction: 0.10, seed: 0}
  weight: 1.5
R12_f10_s1:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 12, length: 200}, rbc_fraction: 0.10, seed: 1}
  weight: 1.5
curved5_f10_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.CurvedVessel, amplitude: 5.0, length: 500.0}, rbc_fraction: 0.10, seed: 0}
  weight: 1
curved15_f10_s0:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.CurvedVessel, amplitude: 15.0, length: 500.0}, rbc_fraction: 0.10, seed: 0}
  weight: 1.5
curved15_f10_s1:
  world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.CurvedVessel, amplitude: 15.0, length: 500.0}, rbc_fraction: 0.10, seed: 1}
  weight: 1.5
