# @package _global_
# The shipped vessel policy: python -m microbot_rl.train experiment=vessels
defaults:
  - override /env: vessels
name: vessels
total_timesteps: 300_000
ship_dir: ${paths.root}/results/policies/vessels
callbacks:
  eval:
    distance: [10.0, 25.0]
    scenes:
      R50_f10:
        _target_: microbot_rl.world.make_scene
        vessel: {_target_: microbot_rl.vessel.StraightVessel, radius: 50, length: 100}
        rbc_fraction: 0.10
        seed: 1000
        scene_dir: ${paths.scene_dir}
      R25_f10:
        _target_: microbot_rl.world.make_scene
        vessel: {_target_: microbot_rl.vessel.StraightVessel, radius: 25, length: 100}
        rbc_fraction: 0.10
        seed: 1000
        scene_dir: ${paths.scene_dir}
