# dwell_uniform_flat's plan with the raster's passes crossed (reference.cross): the four
# passes along x, 43 mm apart, then four along y over the same 172 mm square region,
# joined by a transit along the band outside it; every point of the region is under a
# pass in each direction, so that what a raster leaves across its passes (the seams where
# two passes' faces meet, the face's tilt: docs/removal.md) is spread by the other's. The path is twice as long (112 s at 20 mm/s, 135 s
# per iteration), and each point gets two passes: the target is twice dwell_uniform_flat's
# (0.8 µm), which keeps the planned press in the same part of its 6-24 N bounds (about
# 13 N). Three iterations, each kept as iter_0..iter_2. Discrete ASG as in
# comparison_asg.yaml.
kind: polishing
name: dwell_uniform_crossed_flat
description: >-
  A uniform 0.8 µm over a 172 mm square of the flat plate by a dwell plan of the press along
  a crossed raster (four passes 43 mm apart along x, then four along y, 20 mm/s), corrected
  in closed loop over three iterations; discrete ASG.
seed: 1
duration: 135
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
  start: {clearance: 0.01}
reference:
  shape: raster
  spacing: 0.043
  angle_deg: 0.0
  cross: true
  margin: 0.1355
  speed: 0.02
  hold_at_end: 0.5   # the run ends half a second after its path
process:
  target: {depth_um: 0.8}
  plan:
    kind: dwell
    lever: force
    iterations: 3
    force: {min: 6.0, max: 24.0, rate_max: 10.0}
    regularization: 0.001
