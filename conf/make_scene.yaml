# microbot-make-scene world=straight world.vessel.radius=25 world.rbc_fraction=0.116 world.seed=3
defaults:
  - paths: default
  - world: straight
  - _self_

out_dir: ${paths.scene_dir}
hydra:
  run:
    dir: outputs/make_scene/${now:%Y-%m-%d_%H-%M-%S}
