# SB3 SAC + HerReplayBuffer: a stochastic actor with an entropy bonus tuned automatically; it
# explores through its own policy, so no action noise.
name: sac
learning_rate: 3.0e-4
buffer_size: 300_000
learning_starts: 2_000
batch_size: 128
tau: 0.01
gamma: 0.99
train_freq: 2
gradient_steps: 1
ent_coef: auto
her:
  n_sampled_goal: 4
  n_steps: 1           # rewards summed before bootstrapping (microbot_rl.nav.replay)
  held_share: 0.0      # share of each batch from held transitions (moved < held_step)
  held_step: 1.0       # a (a free step: 2 a)
  goal_selection_strategy: future
noise: null
