# @package hydra.launcher
# Local sweeps: 2 parallel jobs (one per core), each single-threaded.
# python -m microbot_rl.cli.reproduce -m figure=fig4 case=f0_learned,f5_learned hydra/launcher=local
defaults:
  - joblib
n_jobs: 2
backend: loky
