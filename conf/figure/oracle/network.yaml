# @package params.oracle
# The oracle of the network deliveries: a route planned on the known scene through waypoints
# every 10 a of the graph route (planning the whole network's box at once would cost 10^7
# voxels), followed by direct steering (microbot_rl/control/baselines.py OracleRoute; lengths in a).
lookahead: 3.0
corridor: 3.0
resolution: 1.0
clearance: 2.0
waypoint_spacing: 10.0
