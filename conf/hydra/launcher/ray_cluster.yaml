# @package hydra.launcher
# One job per Ray task on a running Ray cluster (`make test-cluster` installs the launcher):
#   ray start --head --port=6379     (on the head node; on the others: ray start --address=<head>:6379)
#   microbot-reproduce -m figure=fig3 case=R50_f5,R50_f10 hydra/launcher=ray_cluster
# Jobs read and write under paths.root, the driver's working directory: every node needs the
# repository at that path (a shared file system) and this package installed.
# (hydra/launcher=ray, the plugin's own option, starts a private Ray instance on this machine.)
defaults:
  - ray
ray:
  init:
    address: auto  # the cluster started on this machine (or $RAY_ADDRESS); else <head>:6379
    object_store_memory: null  # the launcher's default, which Ray refuses when joining a cluster
    runtime_env:
      env_vars: {OMP_NUM_THREADS: "1", NUMBA_NUM_THREADS: "1"}  # one thread a job, as `make figN`
  remote:
    num_cpus: 1  # one core a job
