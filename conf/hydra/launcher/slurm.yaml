# @package hydra.launcher
# Slurm through submitit (pip install -e '.[cluster]'): one case per job.
# python -m microbot_rl.cli.reproduce -m figure=fig3 case=... hydra/launcher=slurm hydra.launcher.partition=<p>
defaults:
  - submitit_slurm
timeout_min: 60
cpus_per_task: 1
mem_gb: 4
nodes: 1
tasks_per_node: 1
array_parallelism: 64
setup:
  - export OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1
