# D(k) = S_m [T_e + (T_s - T_e) exp(-k / T_d)], k = finished episodes (authors: T_d = 10 000).
t_s: 0.3
t_e: 1.0
t_d: 800
# Density curriculum (off with density_start: null): episodes draw only maps whose RBC fraction
# is at most f_end + (f_start - f_end) exp(-k / density_t_d). The cap only approaches f_end, so
# f_end must lie above the densest map's fraction (0.15 for the 0.14 placement ceiling).
density_start: null
density_end: 0.15
density_t_d: 400
