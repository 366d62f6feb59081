# python -m microbot_rl.eval_lowlevel   (make eval-lowlevel)
defaults:
  - paths: default
  - _self_

policies:
  freespace: ${paths.root}/results/policies/freespace
  vessels: ${paths.root}/results/policies/vessels
  vessels_finetune: ${paths.root}/results/policies/vessels_finetune
out: ${paths.root}/results/lowlevel/metrics.csv
seed: 2000            # robot starts/targets/noise; maps below use seeds >= 2000 (training < 1000)
max_steps: 200        # control steps
arrival_threshold: 2.0   # a, inf-norm (tests)

_free: {_target_: microbot_rl.world.make_scene, vessel: {_target_: microbot_rl.vessel.FreeSpace, extent: 100.0}}
_r50: {_target_: microbot_rl.world.make_scene, vessel: {_target_: microbot_rl.vessel.StraightVessel, radius: 50, length: 100}, rbc_fraction: 0.10, seed: 2000}
_r25: {_target_: microbot_rl.world.make_scene, vessel: {_target_: microbot_rl.vessel.StraightVessel, radius: 25, length: 100}, rbc_fraction: 0.10, seed: 2000}
cases:
  - {policy: freespace, world: free, distance: [10, 40], n_episodes: 500, scene: "${_free}"}
  - {policy: vessels, world: free, distance: [10, 40], n_episodes: 500, scene: "${_free}"}
  - {policy: vessels, world: R50_f10, distance: [10, 25], n_episodes: 500, scene: "${_r50}"}
  - {policy: vessels, world: R25_f10, distance: [10, 25], n_episodes: 500, scene: "${_r25}"}
  - {policy: vessels_finetune, world: free, distance: [10, 40], n_episodes: 500, scene: "${_free}"}
  - {policy: vessels_finetune, world: R50_f10, distance: [10, 25], n_episodes: 500, scene: "${_r50}"}
  - {policy: vessels_finetune, world: R25_f10, distance: [10, 25], n_episodes: 500, scene: "${_r25}"}

hydra:
  run:
    dir: outputs/eval_lowlevel/${now:%Y-%m-%d_%H-%M-%S}
