physics:
  _target_: microbot_rl.world.robot.RobotParams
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
  _target_: microbot_rl.world.voxel_sensor.VoxelSensor
  size: 11
  voxel_width: 2.5
world:
  rbc_motion:
    _target_: microbot_rl.world.rbc_motion.RBCMotionParams
    enabled: false
    diffusion: 0.26
    rotational_diffusion: 0.0074
    step: 0.5
    active_radius: 20.0
    mode: brownian
  flow:
    _target_: microbot_rl.world.flow.FlowParams
    kind: uniform
    mean_speed: 0.0
    drive: flow
    inlet_pressure: 0.0
    outlet_pressure: 0.0
env:
  _target_: microbot_rl.nav.registration.vessel_env
  maps:
    R50_f0_s0:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.StraightVessel
          radius: 50
          length: 100
        rbc_fraction: 0.0
        seed: 0
      weight: 0.5
    R50_f5_s0:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.StraightVessel
          radius: 50
          length: 100
        rbc_fraction: 0.05
        seed: 0
      weight: 0.5
    R50_f10_s0:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.StraightVessel
          radius: 50
          length: 100
        rbc_fraction: 0.1
        seed: 0
      weight: 1
    R50_f10_s1:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.StraightVessel
          radius: 50
          length: 100
        rbc_fraction: 0.1
        seed: 1
      weight: 1
    R50_f14_s1:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.StraightVessel
          radius: 50
          length: 100
        rbc_fraction: 0.14
        seed: 1
      weight: 1
    R25_f10_s0:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.StraightVessel
          radius: 25
          length: 100
        rbc_fraction: 0.1
        seed: 0
      weight: 1
    R25_f12_s0:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.StraightVessel
          radius: 25
          length: 100
        rbc_fraction: 0.12
        seed: 0
      weight: 1.5
    R12_f10_s0:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.StraightVessel
          radius: 12
          length: 200
        rbc_fraction: 0.1
        seed: 0
      weight: 2.5
    R12_f10_s1:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.StraightVessel
          radius: 12
          length: 200
        rbc_fraction: 0.1
        seed: 1
      weight: 2.5
    curved5_f10_s0:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.CurvedVessel
          amplitude: 5.0
          length: 500.0
        rbc_fraction: 0.1
        seed: 0
      weight: 1
    curved15_f10_s0:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.CurvedVessel
          amplitude: 15.0
          length: 500.0
        rbc_fraction: 0.1
        seed: 0
      weight: 1.5
    curved15_f10_s1:
      world:
        _target_: microbot_rl.world.spec.WorldSpec
        vessel:
          _target_: microbot_rl.world.vessel.CurvedVessel
          amplitude: 15.0
          length: 500.0
        rbc_fraction: 0.1
        seed: 1
      weight: 1.5
  weights: null
  physics:
    _target_: microbot_rl.world.robot.RobotParams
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
    _target_: microbot_rl.world.voxel_sensor.VoxelSensor
    size: 11
    voxel_width: 2.5
  task:
    _target_: microbot_rl.nav.task.ReachTarget
    arrival_threshold: 3.0
    min_distance: 2.0
    max_distance: 40.0
    path_fraction: 0.0
    lookahead:
    - 13.0
    - 30.0
    blocked_fraction: 0.5
  max_episode_steps: 100
  render_mode: null
  scene_dir: results/scenes
  history: 4
  critic_sensor: null
  rbc_motion:
    _target_: microbot_rl.world.rbc_motion.RBCMotionParams
    enabled: false
    diffusion: 0.26
    rotational_diffusion: 0.0074
    step: 0.5
    active_radius: 20.0
    mode: brownian
  flow:
    _target_: microbot_rl.world.flow.FlowParams
    kind: uniform
    mean_speed: 0.0
    drive: flow
    inlet_pressure: 0.0
    outlet_pressure: 0.0
  flow_scale:
  - 1.0
  - 1.0
policy:
  arch: cpu
  vector_dim: 64
  net_arch:
  - 128
  - 128
  share_features_extractor: false
algo:
  name: ddpg
  learning_rate: 0.0001
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 128
  tau: 0.01
  gamma: 0.99
  train_freq: 2
  gradient_steps: 1
  her:
    n_sampled_goal: 4
    n_steps: 1
    held_share: 0.0
    held_step: 1.0
    goal_selection_strategy: future
  noise:
    _target_: microbot_rl.nav.noise.DecayingOUNoise
    theta: 0.15
    sigma_start: 0.2
    sigma_end: 0.05
    decay_steps: 80000
    dt: 1.0
curriculum:
  t_s: 0.8
  t_e: 1.0
  t_d: 200
  density_start: null
  density_end: 0.15
  density_t_d: 400
callbacks:
  eval:
    eval_freq: 10000
    evaluator:
      _target_: microbot_rl.evaluation.lowlevel.LowLevelEvaluator
      n_episodes: 100
      distance:
      - 10.0
      - 25.0
      max_steps: 200
      arrival_threshold: 2.0
      scene_dir: results/scenes
      seed: 10000
      worlds:
        free: null
        R50_f10:
          _target_: microbot_rl.world.spec.WorldSpec
          vessel:
            _target_: microbot_rl.world.vessel.StraightVessel
            radius: 50
            length: 100
          rbc_fraction: 0.1
          seed: 2000
        R25_f10:
          _target_: microbot_rl.world.spec.WorldSpec
          vessel:
            _target_: microbot_rl.world.vessel.StraightVessel
            radius: 25
            length: 100
          rbc_fraction: 0.1
          seed: 2000
        R12_f10:
          _target_: microbot_rl.world.spec.WorldSpec
          vessel:
            _target_: microbot_rl.world.vessel.StraightVessel
            radius: 12
            length: 100
          rbc_fraction: 0.1
          seed: 2000
        curved15_f10:
          _target_: microbot_rl.world.spec.WorldSpec
          vessel:
            _target_: microbot_rl.world.vessel.CurvedVessel
            amplitude: 15.0
            length: 500.0
          rbc_fraction: 0.1
          seed: 2000
  checkpoint:
    save_freq: 25000
guide:
  _target_: microbot_rl.control.guide.SensedGuide
  window: 15
  min_progress: 4.0
  detour_steps: 10
  sensed_range: 13.75
  resolution: 1.0
  carrot: 4.0
  share: 1.0
  seed: 0
paths:
  root: .
  scene_dir: results/scenes
  output_dir: outputs/train/vessels_robust_memory_still_guided_hard
name: vessels_robust_memory_still_guided_hard
seed: 0
total_timesteps: 200000
n_envs: 1
threads: 1
progress_bar: false
device: auto
resume: null
init_from: results/policies/vessels_robust_memory_still/policy.safetensors
max_wall_clock_s: 2400
ship: false
ship_dir: results/ablation/vessels_robust_memory_still_guided_hard
