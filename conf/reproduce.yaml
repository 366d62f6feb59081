# python -m microbot_rl.cli.reproduce figure=fig4 stage=all
defaults:
  - paths: default
  - physics: default
  - sensor: authors
  - world/rbc_motion: still   # world.rbc_motion: RBCs still (brownian: moving)
  - world/flow: uniform       # world.flow: physics.flow everywhere (poiseuille: the vessel's Poiseuille flow)
  - _self_
  - figure: fig4      # after _self_: a figure may override policy_dir and the rest

stage: all           # compute | aggregate | plot | all
case: null           # one case of the figure (a multirun sweeps them); null = every case
reuse: true          # keep a finished case whose inputs, code version and files are unchanged (false: recompute)
out_dir: ${paths.root}/results/${figure_name}
policy_dir: ${paths.root}/results/policies/vessels_robust_memory_still   # the vessel policy of Figs. 3, 4, S6 and the movies (best on validation maps)

physics:
  noise: true        # every evaluation runs with Brownian noise

hydra:
  run:
    dir: outputs/reproduce/${figure_name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/reproduce/${figure_name}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.override_dirname}
  job:
    chdir: false
