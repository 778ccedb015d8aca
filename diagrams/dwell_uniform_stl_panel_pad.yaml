# dwell_uniform_stl_panel.yaml's plan with a compliant pad under the tool (station.tool:
# the block's collision geometry a compliant hydroelastic body of 40 kPa instead of the
# rigid face). The rigid 43 mm face bears on the panel's crests (its waves up to a
# millimetre under the face) and leaves the troughs: 35 % non-uniformity at a constant
# 15 N, about 40 % with the plan, which presses along the path, not across the face. The
# pad sinks about a millimetre at 15 N (5 mm · p / E, drake_polish.station_tool) and
# follows the waves. Everything else as dwell_uniform_stl_panel.yaml.
kind: polishing
name: dwell_uniform_stl_panel_pad
description: >-
  dwell_uniform_stl_panel with a compliant pad under the tool (hydroelastic modulus 40 kPa,
  station.tool.pad_modulus) in place of the rigid face: a uniform 0.4 µm over a 170 mm
  square of the wavy STL panel, three iterations; discrete ASG.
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
  tool: {pad_modulus: 4.0e4}   # a soft pad: sinks about 1 mm at 15 N (drake_polish.station_tool)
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
