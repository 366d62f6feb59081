# world.rbc_motion: red blood cells still, as in the paper's main results (the default).
# world/rbc_motion=brownian moves them (microbot_rl/world/rbc_motion.py); the other keys say how.
_target_: microbot_rl.world.rbc_motion.RBCMotionParams
enabled: false
diffusion: 0.26              # a^2/tau: Stokes-Einstein for a cell (mean-volume sphere, r = 5.1 a)
rotational_diffusion: 0.0074 # 1/tau: the same for its axis
step: 0.5                    # a: Monte Carlo trial displacement per axis (std)
active_radius: 20.0          # a: cells farther than this from every robot stay put
mode: brownian               # when enabled: brownian (Monte Carlo diffusion) or flow (carried by world.flow)
