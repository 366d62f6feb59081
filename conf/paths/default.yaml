root: ${hydra:runtime.cwd}
scene_dir: ${paths.root}/results/scenes
output_dir: ${hydra:runtime.output_dir}
