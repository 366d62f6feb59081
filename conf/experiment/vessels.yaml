# @package _global_
# The vessel policy from scratch: microbot-train experiment=vessels
defaults:
  - override /env: vessels
name: vessels
total_timesteps: 300_000
callbacks:
  eval:
    evaluator:
      distance: [10.0, 25.0]
      worlds:
        free: null
        R50_f10:
          _target_: microbot_rl.world.spec.WorldSpec
          vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 50, length: 100}
          rbc_fraction: 0.10
          seed: 2000
        R25_f10:
          _target_: microbot_rl.world.spec.WorldSpec
          vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 25, length: 100}
          rbc_fraction: 0.10
          seed: 2000
