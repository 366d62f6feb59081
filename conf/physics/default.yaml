# Robot physics (paper Eq. 6). Units: lengths in robot radii a (1 a = 0.5 µm), time in tau = 1/D_r.
_target_: microbot_rl.world.robot.RobotParams
v_sp: 100.0      # a/tau: 2 a per control step
w_max: 100.0     # rad/tau: turning radius v_sp / w_max = 1 a
t_c: 0.02        # tau, control interval
dt: 0.001        # tau, integration sub-step (authors' code used 0.0002)
d_t: 1.33        # a^2/tau (a = 0.5 µm in blood)
d_r: 1.0         # 1/tau
noise: true      # Brownian noise: off for training, on for every evaluation
flow: [0.0, 0.0, 0.0]   # a/tau, uniform external flow
