# @package hydra.launcher
# Slurm through submitit (`make test-cluster` installs it): one Slurm array task per case or
# training run. Untested here (these machines have no Slurm): tests/test_cluster.py checks only
# that these settings become the batch script that submitit would hand to sbatch.
#   microbot-reproduce -m figure=fig3 case=R50_f5,R50_f10 hydra/launcher=slurm hydra.launcher.partition=<p>
#   microbot-train -m experiment=vessels seed=0,1,2 hydra/launcher=slurm hydra.launcher.partition=<p> hydra.launcher.timeout_min=1440
# A user sets hydra.launcher.<key>: partition, timeout_min, cpus_per_task, mem_gb,
# array_parallelism, and where the cluster needs them account, qos, constraint, or any other
# sbatch option in additional_parameters ({key: value} becomes --key=value). Every node needs the
# repository at the driver's path (paths.root; a shared file system) and this package installed.
defaults:
  - submitit_slurm
partition: null  # the partition the jobs run in; null: the cluster's default partition
timeout_min: 60  # each job's time limit (sbatch --time), enough for a figure case; a training run needs hours
cpus_per_task: 1  # one thread a job (setup below)
mem_gb: 4  # a training run peaks below 1 GB, a figure case lower
nodes: 1
tasks_per_node: 1
array_parallelism: 64  # jobs of the sweep running at once
setup:
  - export OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1
