# @package _global_
# Fig. 3 variants (make figure-variants): Algorithm 1 with the recovery rule (params.recovery)
# and the previous policy (vessels_finetune), on Fig. 3's maps and settings (its params and
# vessels come from conf/figure/fig3.yaml). The table, results/fig3_variants/metrics.csv, puts
# each row beside Fig. 3's own learned row of the same vessel (<metric>_main, from main_metrics).
defaults:
  - fig3
  - _self_
figure_name: fig3_variants
main_metrics: ${paths.root}/results/fig3/metrics.csv
_finetune: ${paths.root}/results/policies/vessels_finetune
# Each variant is a Fig. 3 vessel (its fields interpolated from fig3.yaml's _r12, _r25, ...; map
# seeds written out, as the seed-band test reads them, and tests/test_figure_variants.py checks
# that every variant equals a Fig. 3 case but for the one thing it varies).
_R12: &R12 {kind: "${_r12.kind}", radius: "${_r12.radius}", rbc_fraction: "${_r12.rbc_fraction}", d_s: "${_r12.d_s}", map_seeds: [3001, 3002, 3003, 3004, 3005]}
_R25: &R25 {kind: "${_r25.kind}", radius: "${_r25.radius}", rbc_fraction: "${_r25.rbc_fraction}", d_s: "${_r25.d_s}"}
_R50: &R50 {kind: "${_r50f10.kind}", radius: "${_r50f10.radius}", rbc_fraction: "${_r50f10.rbc_fraction}", d_s: "${_r50f10.d_s}"}
_C15: &C15 {kind: "${_c15.kind}", amplitude: "${_c15.amplitude}", rbc_fraction: "${_c15.rbc_fraction}", d_s: "${_c15.d_s}"}
variant_cases:
  R12_f10_recovery: {<<: *R12, recovery: true}
  R25_f10_recovery: {<<: *R25, recovery: true}
  R50_f10_recovery: {<<: *R50, recovery: true}
  curved_R1_15_recovery: {<<: *C15, recovery: true}
  R12_f10_finetune: {<<: *R12, policy: "${_finetune}"}
  R25_f10_finetune: {<<: *R25, policy: "${_finetune}"}
  R50_f10_finetune: {<<: *R50, policy: "${_finetune}"}
  curved_R1_15_finetune: {<<: *C15, policy: "${_finetune}"}
cases: ${variant_cases}   # replaces Fig. 3's own cases
