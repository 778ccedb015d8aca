# A uniform depth on a user's STL panel (models/parts/wavy_panel_mm.stl as in
# raster_stl_panel.yaml: 360 x 360 mm, a wavy top with slopes up to 9.6 deg) by a dwell
# plan of the press (process.plan, lever force), as dwell_uniform_flat.yaml on the flat
# plate: four passes, the leads and turns outside the region, 20 mm/s along the surface. The
# raster spaces its passes at most `spacing` apart on the surface, and the wavy top is
# longer across them than its projection: a margin of 115.5 mm (a 129 mm band projected, as
# the flat's) is 130 mm on the surface, so 43 mm would take five passes 32 mm apart, the
# faces overlapping by a quarter. The margin 117 mm gives four passes 42 mm apart on the
# surface (the faces meeting with a millimetre to spare) and a 170 mm square region. The
# plan solves the press so that the model's removal is 0.4 µm over the region, simulates
# it, measures the map and plans again from the residual (three iterations, each kept).
# Discrete ASG as in comparison_asg.yaml.
kind: polishing
name: dwell_uniform_stl_panel
description: >-
  A uniform 0.4 µm over a 170 mm square of a user's STL panel (millimetres, off-origin) by a
  dwell plan of the press along a four-pass raster (42 mm apart, 20 mm/s), corrected in
  closed loop over three iterations; discrete ASG.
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
  part:
    shape: mesh
    file: ../models/parts/wavy_panel_mm.stl
    scale: 0.001
    pose: {xyz: [-1.18, -0.68, -0.265], rpy_deg: [0.0, 0.0, 0.0]}
  start: {clearance: 0.01}
reference:
  shape: raster
  spacing: 0.043
  angle_deg: 0.0
  margin: 0.117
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
