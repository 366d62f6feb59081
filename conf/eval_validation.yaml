# microbot-eval --config-name eval_validation   (make validate): model selection. The candidate
# vessel policies on VALIDATION maps (seeds 2001-2004; never training, never figure or test
# maps), the low-level table's protocol otherwise -> results/lowlevel/validation.csv.
defaults:
  - eval_lowlevel
  - _self_

out: ${paths.root}/results/lowlevel/validation.csv
map_seeds: [2001, 2002, 2003, 2004]
wrapped: null          # no wrapped controllers here
policies:              # the memory runs of issue 20 (ablation runs: their weights stay local)
  vessels_robust_memory: ${paths.root}/results/ablation/vessels_robust_memory
  vessels_robust_memory_seed1: ${paths.root}/results/ablation/vessels_robust_memory_seed1
  vessels_robust_memory_still: ${paths.root}/results/policies/vessels_robust_memory_still
  vessels_robust_memory_still_seed1: ${paths.root}/results/ablation/vessels_robust_memory_still_seed1
  vessels_robust_still: ${paths.root}/results/ablation/vessels_robust_still
  vessels_robust_memory_still_critic: ${paths.root}/results/ablation/vessels_robust_memory_still_critic
  vessels_robust_memory_still_more: ${paths.root}/results/ablation/vessels_robust_memory_still_more
  vessels_robust_memory_still_critic_coarse: ${paths.root}/results/ablation/vessels_robust_memory_still_critic_coarse
  vessels_robust_memory_still_guided: ${paths.root}/results/ablation/vessels_robust_memory_still_guided
  vessels_robust_memory_still_guided_hard: ${paths.root}/results/ablation/vessels_robust_memory_still_guided_hard
  vessels_sensor_authors: ${paths.root}/results/ablation/vessels_sensor_authors
  vessels_sensor_mid: ${paths.root}/results/ablation/vessels_sensor_mid
  vessels_sensor_paper: ${paths.root}/results/ablation/vessels_sensor_paper
cases:
  - {policy: vessels_robust, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_chain, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_sac, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_path, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_hard, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_nstep3, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_heldreplay, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_heldreplay2, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_sac_chain, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_chain, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_sac, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_path, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_hard, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_nstep3, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_heldreplay, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_heldreplay2, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_sac_chain, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_chain, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_sac, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_path, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_hard, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_nstep3, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_heldreplay, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_heldreplay2, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_sac_chain, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_chain, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_sac, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_path, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_hard, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_nstep3, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_heldreplay, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_heldreplay2, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_sac_chain, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
# issue 20: the memory runs, and every candidate in the authors' noise-free world (noise: false)
  - {policy: vessels_robust_memory, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_memory_seed1, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_memory_still, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_memory, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_memory_seed1, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_memory_still, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_memory, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_memory_seed1, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_memory_still, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_memory, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_memory_seed1, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_memory_still, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_robust_chain, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_robust_memory, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_robust_memory_seed1, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_robust_memory_still, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
# issue 20: the noise-free continuations, with memory (second seed) and without (the control)
  - {policy: vessels_robust_memory_still_seed1, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_still, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_memory_still_seed1, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_still, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_memory_still_seed1, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_still, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_memory_still_seed1, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_still, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_memory_still_seed1, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_robust_still, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
# issue 20: the asymmetric critic, and its control at equal wall clock
  - {policy: vessels_robust_memory_still_critic, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_memory_still_more, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_memory_still_guided, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_memory_still_guided_hard, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_memory_still_critic, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_memory_still_more, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_memory_still_guided, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_memory_still_guided_hard, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_memory_still_critic, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_memory_still_more, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_memory_still_guided, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_memory_still_guided_hard, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_memory_still_critic, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_memory_still_more, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_memory_still_guided, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_memory_still_guided_hard, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_memory_still_critic, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_robust_memory_still_more, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_robust_memory_still_guided, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_robust_memory_still_guided_hard, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
# issue 20: the asymmetric critic with a coarse cube (the actor's voxel count)
  - {policy: vessels_robust_memory_still_critic_coarse, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_robust_memory_still_critic_coarse, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_robust_memory_still_critic_coarse, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_robust_memory_still_critic_coarse, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_robust_memory_still_critic_coarse, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
# issue 20: the sensor study, each from scratch for 40 min
  - {policy: vessels_sensor_authors, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_sensor_mid, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_sensor_paper, world_name: R50_f10, distance: [10, 25], world: "${_r50}"}
  - {policy: vessels_sensor_authors, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_sensor_mid, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_sensor_paper, world_name: R25_f10, distance: [10, 25], world: "${_r25}"}
  - {policy: vessels_sensor_authors, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_sensor_mid, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_sensor_paper, world_name: R12_f10, distance: [10, 25], world: "${_r12}"}
  - {policy: vessels_sensor_authors, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_sensor_mid, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_sensor_paper, world_name: curved15_f10, distance: [10, 25], world: "${_c15}"}
  - {policy: vessels_sensor_authors, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_sensor_mid, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
  - {policy: vessels_sensor_paper, world_name: R50_f10_noiseless, distance: [10, 25], world: "${_r50}", noise: false}
