# @package _global_
# The policy fine-tuned in vessel networks with blood flow (issue 19 §5): the weights of the
# shipped vessels_robust, a fresh replay buffer, its fine-tuning recipe (learning rate 1e-4,
# less exploration noise), Brownian noise on, and the network mixture (conf/env/maps/network.yaml:
# bifurcating trees at hematocrit 0-20 %, each in its Hagen-Poiseuille flow, and some straight and
# curved vessels of the robust mixture). Each episode scales its map's flow by a factor uniform
# in env.flow_scale (mean parent speed 0-1 v_sp); in a network every target lies 10-25 a ahead
# along the lumen (env.task.lookahead). Model selection reads the validation maps of
# vessels_robust (straight and curved, seeds 2000-2999).
#   microbot-train experiment=vessels_network
defaults:
  - vessels_robust
  - override /env/maps: network
  - _self_
name: vessels_network
init_from: ${paths.root}/results/policies/vessels_robust/policy.safetensors
total_timesteps: 200_000
max_wall_clock_s: 2400   # 40 min
env:
  flow_scale: [0.0, 1.0]
  task:
    lookahead: [10.0, 25.0]
algo:
  learning_rate: 1.0e-4
  learning_starts: 5_000
  noise:
    sigma_start: 0.2
    sigma_end: 0.05
    decay_steps: 80_000
curriculum:
  t_s: 0.8
  t_d: 200
