# @package _global_
# Fig. 4 variants (make figure-variants): Algorithm 1 with the recovery rule (params.recovery)
# and the previous policy (vessels_finetune), on Fig. 4's maps and settings (its params and d_s
# per fraction come from conf/figure/fig4.yaml). The table, results/fig4_variants/metrics.csv,
# puts each row beside Fig. 4's own learned row of the same fraction (<metric>_main).
defaults:
  - fig4
  - _self_
figure_name: fig4_variants
main_metrics: ${paths.root}/results/fig4/metrics.csv
_finetune: ${paths.root}/results/policies/vessels_finetune
_F0: &F0 {rbc_fraction: "${_f0.rbc_fraction}", d_s: "${_f0.d_s}"}
_F5: &F5 {rbc_fraction: "${_f5.rbc_fraction}", d_s: "${_f5.d_s}"}
_F10: &F10 {rbc_fraction: "${_f10.rbc_fraction}", d_s: "${_f10.d_s}"}
variant_cases:
  f5_recovery: {<<: *F5, recovery: true}
  f10_recovery: {<<: *F10, recovery: true}
  f0_finetune: {<<: *F0, policy: "${_finetune}"}
  f5_finetune: {<<: *F5, policy: "${_finetune}"}
  f10_finetune: {<<: *F10, policy: "${_finetune}"}
cases: ${variant_cases}   # replaces Fig. 4's own cases
