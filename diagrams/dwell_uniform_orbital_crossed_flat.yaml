# dwell_uniform_orbital_flat's plan with the raster's passes crossed (reference.cross), as
# dwell_uniform_crossed_flat.yaml is dwell_uniform_flat.yaml's: the four passes along x,
# 43 mm apart, then four along y over the same 172 mm square region. Uncrossed, the feed
# plan left 5.8 % non-uniformity, most of it across the passes (the residual's mean along
# them, 1.30 of its 1.87 µm RMS: a tilt across the upper two passes), which a feed along
# the path cannot reach; crossed, that structure lies along the second set's passes, where
# the feed does (docs/removal.md, "By the feed, with an orbital pad"). Each point gets two
# passes: the target is twice the uncrossed plan's (64 µm), which keeps the planned feed
# inside its 14-40 mm/s. The path is 2.27 m; each run ends half a second after it
# (reference.hold_at_end). Discrete ASG as in comparison_asg.yaml.
kind: polishing
name: dwell_uniform_orbital_crossed_flat
description: >-
  A uniform 64 µm over a 172 mm square of the flat plate by a dwell plan of the feed
  (14-40 mm/s at 15 N) with an orbital pad (6000 orbits/min, 2.5 mm) along a crossed raster
  (four passes 43 mm apart along x, then four along y), corrected in closed loop over three
  iterations; discrete ASG.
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
  hold_at_end: 0.5
process:
  tool_motion: {kind: orbital, rpm: 6000.0, eccentricity: 0.0025}
  target: {depth_um: 64.0}
  plan:
    kind: dwell
    lever: feed
    iterations: 3
    speed: {min: 0.014, max: 0.04}
    accel_max: 0.05
    regularization: 0.001
