# A figure correction on the flat plate by a dwell plan of the press: the form error in
# maps/figure_error.npz (a smooth bump 30 mm wide along the passes and 80 mm across them,
# plus a tilt along x: about 0.55 µm peak to valley over the region; written by
# scripts/make_figure_error_map.py) is the depth to remove, up to a uniform layer the plan
# chooses. The raster and the loop as in dwell_uniform_flat.yaml (four passes 43 mm apart,
# a 172 mm square region, 20 mm/s, three iterations each kept); the press varies along the
# passes, so the form is followed along x finely and across the passes at their spacing.
kind: polishing
name: dwell_figure_flat
description: >-
  A figure correction (a bump and a tilt, about 0.55 µm peak to valley) over a 172 mm square
  of the flat plate by a dwell plan of the press along a four-pass raster (43 mm apart,
  20 mm/s), corrected in closed loop over three iterations; discrete ASG.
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
  target: {map: maps/figure_error.npz}
  plan:
    kind: dwell
    lever: force
    iterations: 3
    force: {min: 6.0, max: 24.0, rate_max: 10.0}
    regularization: 0.001
