# SB3 DDPG + HerReplayBuffer. Authors: Adam lr 1e-5, batch 64, buffer 5e4-5e5, tau 0.01,
# gamma 0.99, OU(theta 0.15, sigma 0.5 -> 0.1 over 1e6 steps, dt 1). Ours: a larger learning
# rate and batch, and a shorter noise decay, to train within hours on a CPU.
name: ddpg            # ddpg | td3 | sac (microbot_rl.nav.algorithms.ALGORITHMS)
learning_rate: 3.0e-4
buffer_size: 300_000
learning_starts: 2_000
batch_size: 128
tau: 0.01
gamma: 0.99
train_freq: 2
gradient_steps: 1
her:
  n_sampled_goal: 4
  n_steps: 1           # rewards summed before bootstrapping (microbot_rl.nav.replay)
  held_share: 0.0      # share of each batch from held transitions (moved < held_step)
  held_step: 1.0       # a (a free step: 2 a)
  goal_selection_strategy: future
noise:
  _target_: microbot_rl.nav.noise.DecayingOUNoise
  theta: 0.15
  sigma_start: 0.5
  sigma_end: 0.1
  decay_steps: 150_000
  dt: 1.0
