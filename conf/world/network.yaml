# Vessel network (microbot_rl/world/network.py): a seeded bifurcating tree by Murray's law, or a
# centreline file (world.network.file). A 3-generation tree from 50 a spans ~360 x 210 x 360 a:
# its query grid is ~8 bytes per a^3 of that box at grid_fine 0.5, hence 1.0 here (speed and
# memory only, never an answer).
_target_: microbot_rl.world.network.network_world
network:
  file: null              # .json (docs/network_format.md), .vtp or .vtk centrelines; null: generate a tree
  scale: 1.0              # a per file unit of a VTK file (1 mm = 2000 a)
  radius_array: MaximumInscribedSphereRadius   # the VTK point array of the radius (VMTK's name)
  # the generator (ignored when file is set); lengths in a, angles in degrees
  generations: 3          # bifurcation levels below the root edge, 1-6
  root_radius: 50.0       # a (25 µm)
  min_radius: 12.0        # a: no child is thinner (the smaller child is floored, Murray's sum kept)
  asymmetry: 1.0          # smaller child radius / larger, (0, 1]
  murray_exponent: 3.0    # r_parent^k = sum r_child^k
  root_length: 120.0
  length_ratio: 0.8       # each generation's length / its parent's
  lengths: null           # or one length per level, the root's first
  branching_angle: 40.0   # each child to its parent's direction
  plane_rotation: 90.0    # turn of the bifurcation plane per level (90: a 3-D tree)
  angle_jitter: 5.0       # std of the angles
  length_jitter: 0.1      # lengths scaled by U(1 - j, 1 + j)
  bend: 0.0               # sagitta / chord of each child's arc (0: straight edges)
  bend_points: 6          # interior centreline points of a bent edge
  seed: 0                 # the tree's seed (world.seed places the RBCs)
rbc_fraction: 0.0       # RBC volume / lumen volume: sequential <= 0.25, packed <= 0.30
seed: 0
grid_fine: 1.0
placement_voxel: 0.4
placement: sequential    # or packed: the RBC fractions sequential placement cannot reach (world/spec.py PLACEMENTS)
