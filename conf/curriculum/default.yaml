# D(k) = S_m [T_e + (T_s - T_e) exp(-k / T_d)], k = finished episodes (authors: T_d = 10 000).
t_s: 0.3
t_e: 1.0
t_d: 800
