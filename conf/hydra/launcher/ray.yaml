# @package hydra.launcher
# A Ray cluster (pip install -e '.[cluster]'; `ray start` on the nodes first): one case per task.
# python -m microbot_rl.cli.reproduce -m figure=fig3 case=... hydra/launcher=ray
defaults:
  - ray
ray:
  init:
    address: auto
  remote:
    num_cpus: 1
