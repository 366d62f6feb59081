# Vessels with RBCs. maps: null = the authors' mixture
# (microbot_rl.nav.registration.AUTHORS_MIXTURE: free R50, R50 5 %, R50 10 %, R25 10 %, R12 10 %),
# a mixture by name, {name: {world: <world spec>, weight: w}} (conf/env/maps/, e.g.
# /env/maps: robust in an experiment's defaults), or a list of world specs (conf/world/) with
# weights beside it; training seeds < 1000.
# S_m is 40 a (not max(H, 2R) = 100-200 a as in the authors' code): the high-level controller
# sets targets 13-30 a away, and the shorter episodes train faster on a CPU.
_target_: microbot_rl.nav.registration.vessel_env
maps: null
weights: null     # relative frequencies of a list of maps (null: uniform)
physics: ${physics}
sensor: ${sensor}
task:
  _target_: microbot_rl.nav.task.ReachTarget
  arrival_threshold: 3.0
  min_distance: 2.0
  max_distance: 40.0
  path_fraction: 0.0       # share of targets set as Algorithm 1 sets them, d_s ahead on a random path
  lookahead: [13.0, 30.0]  # a: the range of that d_s
  blocked_fraction: 0.0    # share of targets behind a cell (the straight line passes through one)
max_episode_steps: 100
render_mode: null        # rgb_array: env.render() returns a frame (RecordVideo)
scene_dir: ${paths.scene_dir}
history: 0               # control steps of motion memory in the observation (0: none, the paper's)
critic_sensor: null      # an asymmetric critic's own, larger sensor (conf/sensor keys); the actor never reads it
rbc_motion: ${world.rbc_motion}   # still unless world/rbc_motion=brownian
flow: ${world.flow}      # the flow of every map without its own (env.maps.<name>.flow: world.flow's keys)
flow_scale: [1.0, 1.0]   # each episode's flow is its map's times a factor uniform in this range
