# @package _global_
# A vessels_robust_chain link with a density curriculum (issue 8): episodes draw only maps
# whose RBC fraction is at most 0.15 - 0.07 exp(-k / 400) after k episodes, so the 10 % maps
# join after ~135 episodes, the 12 % ones after ~340 and the 14 % ones (the placement ceiling
# in R50; R25 jams near 12.8 %, R12 and the curved vessels near 10 %) after ~780. Two denser
# maps join the chain's mixture; everything else is the chain link's (warm start from
# vessels_robust, lr 1e-4, sigma 0.2 -> 0.05, 81 min), so the chain link is its control.
#   microbot-train experiment=ablation/vessels_robust_density
defaults:
  - /experiment/ablation/vessels_robust_chain
  - _self_
name: vessels_robust_density
env:
  maps:   # the chain's mixture and two denser maps
    R50_f14_s2:
      world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 50, length: 100}, rbc_fraction: 0.14, seed: 2}
      weight: 1
    R25_f12_s1:
      world: {_target_: microbot_rl.world.spec.WorldSpec, vessel: {_target_: microbot_rl.world.vessel.StraightVessel, radius: 25, length: 100}, rbc_fraction: 0.12, seed: 1}
      weight: 1.5
curriculum:
  density_start: 0.08
  density_end: 0.15
  density_t_d: 400
