# @package _global_
# The vessel policy trained where it is used (issue 8): warm-started from vessels_finetune
# (a recorded parent), Brownian noise on during training, and a mixture that adds the hard
# vessels (R12, curved R1 = 5 and 15, R50 at the 14 % placement ceiling). Model selection
# reads the validation maps (seeds 2000-2999) only.
#   microbot-train experiment=vessels_robust
defaults:
  - vessels
  - /env/maps: robust   # env.maps: the mixture by name, each map with its weight
  - _self_
name: vessels_robust
init_from: ${paths.root}/results/policies/vessels_finetune/policy.safetensors
total_timesteps: 250_000
physics:
  noise: true
algo:
  learning_starts: 5_000
  noise:
    sigma_start: 0.3
    decay_steps: 100_000
curriculum:
  t_s: 0.6
  t_d: 400
callbacks:
  eval:
    evaluator:
      distance: [10.0, 25.0]
      worlds:
        R12_f10:
          _target_: microbot_rl.world.spec.WorldSpec
          vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 12, length: 100}
          rbc_fraction: 0.10
          seed: 2000
        curved15_f10:
          _target_: microbot_rl.world.spec.WorldSpec
          vessel: {_target_: microbot_rl.world.vessel.CurvedVessel, amplitude: 15.0, length: 500.0}
          rbc_fraction: 0.10
          seed: 2000
