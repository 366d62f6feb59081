# world.rbc_motion: red blood cells carried by the blood flow (world.flow): each control step a
# cell moves by the flow at its centre times t_c, shortened or skipped where it would overlap
# another cell, the wall or a robot; past the outlet it re-enters at the inlet (straight vessels).
defaults:
  - still
  - _self_
enabled: true
mode: flow
