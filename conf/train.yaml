# microbot-train experiment=freespace   (python -m microbot_rl.cli.train; see conf/experiment/)
defaults:
  - physics: default
  - sensor: authors
  - world/rbc_motion: still   # world.rbc_motion: RBCs still (brownian: moving)
  - world/flow: uniform       # world.flow: physics.flow everywhere (poiseuille: the vessel's Poiseuille flow)
  - env: freespace
  - policy: cpu
  - algo: ddpg_her
  - curriculum: default
  - callbacks: default
  - guide: null              # guided exploration in training (sensed: conf/guide/sensed.yaml)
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
device: auto          # torch device of the learner: auto = the GPU when present, else CPU
resume: null          # <run_dir>/checkpoint (its newest step_*) or one step_* directory
init_from: null       # a policy.safetensors (or its directory) whose weights a fresh run starts from (warm start)
max_wall_clock_s: null  # stop (and finish normally) after this much training, resumes included
ship: false           # copy the final policy, config, provenance and curve to ship_dir
ship_dir: ${paths.root}/results/policies/${name}

physics:
  noise: false        # the authors trained without Brownian noise; every evaluation has it on
