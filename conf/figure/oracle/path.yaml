# @package params.oracle
# The oracle of the axis path cases: a route planned on the known scene, followed by direct
# steering (microbot_rl/control/baselines.py OracleRoute; lengths in a).
lookahead: 3.0
corridor: 3.0
resolution: 0.5
clearance: 2.0
waypoint_spacing: null   # plan along the path itself
