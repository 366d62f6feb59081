# @package params.oracle
# The oracle of the patrol (Fig. 4): the route through the Algorithm 1 trace of the helix
# (waypoints every waypoint_spacing a), on a coarser grid.
lookahead: 3.0
corridor: 3.0
resolution: 1.0
clearance: 1.0
clearance_weight: 1.0
waypoint_spacing: 10.0
