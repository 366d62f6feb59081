# world.rbc_motion: red blood cells carried by the blood flow (microbot_rl/world/rbc_flow.py):
# each control step a cell moves along its vessel segment at the Poiseuille speed of its centre,
# shortened or skipped where it would overlap another cell, the wall or a robot; at a junction it
# takes a daughter with probability proportional to the daughter's flow, past an outlet it
# re-enters at an inlet. Straight vessels and networks; needs world/flow=poiseuille.
defaults:
  - still
  - _self_
enabled: true
mode: flow
