eval:
  eval_freq: 10_000
  n_episodes: 100
  distance: [10.0, 40.0]
  max_steps: 200
  arrival_threshold: 2.0
  scenes:
    free:
      _target_: microbot_rl.world.make_scene
      vessel: {_target_: microbot_rl.vessel.FreeSpace, extent: 100.0}
checkpoint:
  save_freq: 25_000
