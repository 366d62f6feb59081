# world.rbc_motion: red blood cells carried by the blood flow (microbot_rl/world/rbc_flow.py):
# each control step a cell moves along its vessel segment at the Poiseuille speed of its centre,
# shortened, moved as a train with the cell in its way, or skipped where it would overlap another
# cell, the wall or a robot; before a junction it is drawn a daughter with probability
# proportional to the daughter's flow and steers towards its side, past an outlet it re-enters
# at an inlet. Straight vessels and networks; needs world/flow=poiseuille.
defaults:
  - still
  - _self_
enabled: true
mode: flow
