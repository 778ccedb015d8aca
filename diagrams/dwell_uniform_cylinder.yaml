# A uniform depth on the 0.5 m cylinder (axis along x, convex like a hood) by a dwell plan
# of the press (process.plan, lever force), as dwell_uniform_flat.yaml on the flat plate:
# four passes 43 mm apart, here across the axis (along y, around the curvature, as in
# raster_cylinder.yaml: the flat face touches the cylinder along a strip parallel to the
# axis, which spans the pass's width), the margin 135.5 mm (a 172 mm square region, the
# normal turning by up to 9.9 deg over it), 20 mm/s along the surface, the leads and turns
# outside the region. The plan solves the press so that the model's removal is 0.4 µm over
# the region, simulates it, measures the map and plans again from the residual (three
# iterations, each kept). Discrete ASG as in comparison_asg.yaml.
# The part's grid across the axis is 5 mm (station.part.resolution), not the default R/25 =
# 20 mm: the flat face bears harder where two facets meet, and at 20 mm those ridges, one
# every 20 mm around the curve, left 13.2 % non-uniformity (0.048 of the residual's
# 0.053 µm RMS). Checked against finer grids (docs/removal.md, "On the cylinder"): 20, 10,
# 5 and 2.5 mm left 13.2, 7.7, 7.4 and 7.4 % (the chosen iterations); 5 mm is within 0.1
# point of 2.5 mm at every iteration and 0.6 below the <= 8 % target, and with the map
# sampled at a lattice four times finer its constant-press map is within 2.2 % of 2.5 mm's
# cell by cell (10 mm: 4.3 %). The lattice as shipped added about two points here (the
# first plan 7.5 %, at the finer lattice 5.3 %); since a sliver the lattice misses is
# sampled along its length, not at its centroid, the plan leaves 6.8 % (the grid study's
# figures are of the centroids). Its three iterations took 6.7 min against
# 5.3 at 20 mm (two simulations on two cores; 75 s each, before the runs ended with their
# paths). Along the axis the grid stays the default
# 100 mm: the cylinder is straight there.
kind: polishing
name: dwell_uniform_cylinder
description: >-
  A uniform 0.4 µm over a 172 mm square of the 0.5 m cylinder by a dwell plan of the press
  along a four-pass raster across the axis (43 mm apart, 20 mm/s), corrected in closed loop
  over three iterations, the part's mesh 5 mm across the axis; discrete ASG.
seed: 1
duration: 75
controller:
  switching_gain:
    law: M5
    adapt: weights
    mu: 0.02
    relax_samples: 2
    u_plus: 0.84
    weights: [0.01, 1.0, 1.0]
  level2:
    tracked_axes: [x, y, gamma]
station:
  part: {shape: cylinder, radius: 0.5, axis: x, resolution: 0.005}
  start: {clearance: 0.01}
reference:
  shape: raster
  spacing: 0.043
  angle_deg: 90.0
  margin: 0.1355
  speed: 0.02
  hold_at_end: 0.5   # the run ends half a second after its path
process:
  target: {depth_um: 0.4}
  plan:
    kind: dwell
    lever: force
    iterations: 3
    force: {min: 6.0, max: 24.0, rate_max: 10.0}
    regularization: 0.001
