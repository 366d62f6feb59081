# The learning curve: every eval_freq steps the evaluator scores the policy (noise on) on
# validation maps (seeds 2000-2999: never training maps, never figure maps).
eval:
  eval_freq: 10_000
  evaluator:
    _target_: microbot_rl.evaluation.lowlevel.LowLevelEvaluator
    n_episodes: 100
    distance: [10.0, 40.0]   # a, start-target Euclidean distance
    max_steps: 200           # control steps
    arrival_threshold: 2.0   # a, inf-norm (tests)
    scene_dir: ${paths.scene_dir}
    seed: 10_000             # starts, targets and noise
    worlds:
      free:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel: {_target_: microbot_rl.world.vessel.FreeSpace, extent: 100.0}
checkpoint:
  save_freq: 25_000
