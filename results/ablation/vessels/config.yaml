physics:
  _target_: microbot_rl.robot.RobotParams
  v_sp: 100.0
  w_max: 100.0
  t_c: 0.02
  dt: 0.001
  d_t: 1.33
  d_r: 1.0
  noise: false
  flow:
  - 0.0
  - 0.0
  - 0.0
sensor:
  _target_: microbot_rl.voxel_sensor.VoxelSensor
  size: 11
  voxel_width: 2.5
env:
  _target_: microbot_rl.nav.registration.vessel_env
  maps: null
  weights: null
  physics:
    _target_: microbot_rl.robot.RobotParams
    v_sp: 100.0
    w_max: 100.0
    t_c: 0.02
    dt: 0.001
    d_t: 1.33
    d_r: 1.0
    noise: false
    flow:
    - 0.0
    - 0.0
    - 0.0
  sensor:
    _target_: microbot_rl.voxel_sensor.VoxelSensor
    size: 11
    voxel_width: 2.5
  task:
    _target_: microbot_rl.nav.task.ReachTarget
    arrival_threshold: 3.0
    min_distance: 2.0
    max_distance: 40.0
  max_episode_steps: 100
  scene_dir: results/scenes
policy:
  arch: cpu
  vector_dim: 64
  net_arch:
  - 128
  - 128
  share_features_extractor: false
algo:
  learning_rate: 0.0003
  buffer_size: 300000
  learning_starts: 2000
  batch_size: 128
  tau: 0.01
  gamma: 0.99
  train_freq: 2
  gradient_steps: 1
  her:
    n_sampled_goal: 4
    goal_selection_strategy: future
  noise:
    _target_: microbot_rl.nav.noise.DecayingOUNoise
    theta: 0.15
    sigma_start: 0.5
    sigma_end: 0.1
    decay_steps: 150000
    dt: 1.0
curriculum:
  t_s: 0.3
  t_e: 1.0
  t_d: 800
callbacks:
  eval:
    eval_freq: 10000
    n_episodes: 100
    distance:
    - 10.0
    - 25.0
    max_steps: 200
    arrival_threshold: 2.0
    scenes:
      free:
        _target_: microbot_rl.world.make_scene
        vessel:
          _target_: microbot_rl.vessel.FreeSpace
          extent: 100.0
      R50_f10:
        _target_: microbot_rl.world.make_scene
        vessel:
          _target_: microbot_rl.vessel.StraightVessel
          radius: 50
          length: 100
        rbc_fraction: 0.1
        seed: 1000
        scene_dir: results/scenes
      R25_f10:
        _target_: microbot_rl.world.make_scene
        vessel:
          _target_: microbot_rl.vessel.StraightVessel
          radius: 25
          length: 100
        rbc_fraction: 0.1
        seed: 1000
        scene_dir: results/scenes
  checkpoint:
    save_freq: 25000
paths:
  root: .
  scene_dir: results/scenes
  output_dir: outputs/train/vessels/final
name: vessels
seed: 0
total_timesteps: 225000
n_envs: 1
threads: 1
progress_bar: false
resume: outputs/train/vessels/main/checkpoint
init_from: null
ship_dir: results/policies/vessels
