# A uniform depth on the flat plate by a dwell plan of the press (process.plan, lever
# force: the pad only translates, so its removal per metre is k_p·F whatever the feed).
# A small raster to keep the closed loop cheap: four passes 43 mm apart (the face's own
# side, so that the passes tile the region), the margin 135.5 mm (a 172 mm square region),
# 20 mm/s, the leads and turns outside the region as in raster_flat.yaml. The plan solves
# the press along the path so that the model's removal is 0.4 µm over the region, then
# simulates it, measures the map and plans again from the residual (three iterations,
# each kept as iter_0..iter_2). Discrete ASG as in comparison_asg.yaml.
kind: polishing
name: dwell_uniform_flat
description: >-
  A uniform 0.4 µm over a 172 mm square of the flat plate by a dwell plan of the press along
  a four-pass raster (43 mm apart, 20 mm/s), corrected in closed loop over three
  iterations; discrete ASG.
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
  start: {clearance: 0.01}
reference:
  shape: raster
  spacing: 0.043
  angle_deg: 0.0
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
