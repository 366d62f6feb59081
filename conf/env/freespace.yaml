# Free space: targets up to max_distance (a, inf-norm) away once the curriculum is complete.
_target_: microbot_rl.nav.registration.freespace_env
physics: ${physics}
sensor: ${sensor}
task:
  _target_: microbot_rl.nav.task.ReachTarget
  arrival_threshold: 3.0   # a, inf-norm (authors' finishThresh in training)
  min_distance: 2.0
  max_distance: 45.0       # S_m (a): the curriculum's final cap
  path_fraction: 0.0       # share of targets set as Algorithm 1 sets them, d_s ahead on a random path
  lookahead: [13.0, 30.0]  # a: the range of that d_s
  blocked_fraction: 0.0    # share of targets behind a cell (the straight line passes through one)
max_episode_steps: 100
history: 0               # control steps of motion memory in the observation (0: none, the paper's)
critic_sensor: null      # an asymmetric critic's own, larger sensor (conf/sensor keys); the actor never reads it
render_mode: null        # rgb_array: env.render() returns a frame (RecordVideo)
