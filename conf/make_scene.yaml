# python -m microbot_rl.make_scene world=straight world.vessel.radius=25 world.rbc_fraction=0.116
defaults:
  - world: straight
  - _self_

out_dir: ${hydra:runtime.cwd}/results/scenes
hydra:
  run:
    dir: outputs/make_scene/${now:%Y-%m-%d_%H-%M-%S}
