# microbot-eval   (make eval-lowlevel): the shipped low-level policies, noise on, on test maps
# (seeds 3000-6999: never training, never validation). Each case runs on every map of its
# world and reports the mean over maps with a 95 % t-interval across maps.
# Your own map: microbot-eval policy_dir=results/policies/vessels_robust world=straight
# world.vessel.radius=25 world.rbc_fraction=0.1 world.seed=4100   (or map=<file.npz>)
defaults:
  - paths: default
  - world: null       # your own world (conf/world/: straight, curved, free); with policy_dir=
  - _self_

n_jobs: 2             # processes the shipped table's (case, map) pairs run on (the table is the same)
device: auto          # torch device: auto = the GPU when present, else CPU
policy_dir: null      # your own map: one policy directory (with world=... or map=...)
map: null             # your own map: a saved map (.npz from microbot-make-scene)
world_seeds: null     # your own world on these map seeds (null: world.seed)
distance: [10, 25]    # a, start-target distance on your own map

policies:
  freespace: ${paths.root}/results/policies/freespace
  vessels: ${paths.root}/results/ablation/vessels
  vessels_finetune: ${paths.root}/results/policies/vessels_finetune
  vessels_robust: ${paths.root}/results/policies/vessels_robust
  vessels_robust_memory_still: ${paths.root}/results/policies/vessels_robust_memory_still
  vessels_robust_td3: ${paths.root}/results/policies/vessels_robust_td3
  vessels_robust_chain: ${paths.root}/results/ablation/vessels_robust_chain
  vessels_robust_sac: ${paths.root}/results/policies/vessels_robust_sac
  vessels_robust_path: ${paths.root}/results/ablation/vessels_robust_path
  vessels_robust_hard: ${paths.root}/results/ablation/vessels_robust_hard
  vessels_robust_nstep3: ${paths.root}/results/ablation/vessels_robust_nstep3
  vessels_robust_heldreplay: ${paths.root}/results/ablation/vessels_robust_heldreplay
  vessels_robust_heldreplay2: ${paths.root}/results/ablation/vessels_robust_heldreplay2
  vessels_robust_sac_chain: ${paths.root}/results/ablation/vessels_robust_sac_chain
# The reference row: the route oracle (knows the map; control/baselines.PointRouteOracle) on
# the same episodes (same starts, targets, orientations and noise seed as every policy).
route_oracle:
  _target_: microbot_rl.control.baselines.PointRouteOracle
# Controllers built on a shipped policy (control/): name -> its _target_ and the name (in
# policies above) of the policy it wraps.
wrapped:
  vessels_robust_critic_search:   # the critic picks the action (issue 8: it does not help)
    _target_: microbot_rl.control.learned.CriticSearchController
    policy: vessels_robust
    grid: 9
out: null            # null: results/lowlevel/metrics.csv, or lowlevel.csv in the run dir (own map)
seed: 4000            # robot starts, targets and noise
max_steps: 200        # control steps
arrival_threshold: 2.0   # a, inf-norm (tests)
n_episodes: 200       # per map
map_seeds: [4001, 4002, 4003, 4004, 4005]   # 4000 jams for R12 at 10 %

_free: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.FreeSpace, extent: 100.0}}
_r50: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 50, length: 100}, rbc_fraction: 0.10}
_r25: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 25, length: 100}, rbc_fraction: 0.10}
_r12: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 12, length: 100}, rbc_fraction: 0.10}
_c15: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.CurvedVessel, amplitude: 15.0, length: 500.0}, rbc_fraction: 0.10}
cases:
  - {policy: freespace, world_name: free, distance: [10, 40], world: "${_free}"}
  - {policy: vessels, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_finetune, world_name: free, distance: [10, 40], world: "${_free}"}
  - {policy: vessels_finetune, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_finetune, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_finetune, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_finetune, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust, world_name: free, distance: [10, 40], world: "${_free}"}
  - {policy: vessels_robust, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_memory_still, world_name: free, distance: [10, 40], world: "${_free}"}
  - {policy: vessels_robust_memory_still, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_memory_still, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_memory_still, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_memory_still, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  # noise off: the authors' world, where only the policy frees a robot held behind a cell (issue 20)
  - {policy: vessels_robust, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_robust_memory_still, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: route_oracle, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: route_oracle, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_critic_search, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_td3, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_td3, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_td3, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_chain, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_chain, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_chain, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_sac, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_sac, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_sac, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_path, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_path, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_path, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_hard, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_hard, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_hard, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_nstep3, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_nstep3, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_nstep3, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_heldreplay, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_heldreplay2, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_sac_chain, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_heldreplay, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_heldreplay2, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_sac_chain, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_heldreplay, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_heldreplay2, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_sac_chain, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}

hydra:
  run:
    dir: outputs/eval_lowlevel/${now:%Y-%m-%d_%H-%M-%S}
