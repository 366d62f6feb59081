run:
  dir: outputs/train/${name}/${now:%Y-%m-%d_%H-%M-%S}
sweep:
  dir: multirun/train/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
