# @package _global_
# A few hundred steps end to end (tests): microbot-train experiment=smoke
name: smoke
total_timesteps: 300
progress_bar: false
algo:
  learning_starts: 100
  batch_size: 32
  buffer_size: 2_000
callbacks:
  eval:
    eval_freq: 200
    evaluator:
      n_episodes: 4
      max_steps: 20
  checkpoint:
    save_freq: 200
