# python -m microbot_rl.train experiment=freespace        (see conf/experiment/)
defaults:
  - physics: default
  - sensor: authors
  - env: freespace
  - policy: cpu
  - algo: ddpg_her
  - curriculum: default
  - callbacks: default
  - paths: default
  - hydra: default
  - _self_
  - experiment: null

name: ${hydra:runtime.choices.env}
seed: 0
total_timesteps: 200_000
n_envs: 1
threads: 1            # torch intra-op threads; 1 per process is fastest on these 2-core machines
progress_bar: true
resume: null          # a checkpoint directory (<run_dir>/checkpoint) to continue from
init_from: null       # a policy.pt whose weights a fresh run starts from (fine-tuning)
ship_dir: null        # copy the final policy, config, summary and learning curve here

physics:
  noise: false        # the authors trained without Brownian noise; every evaluation has it on
