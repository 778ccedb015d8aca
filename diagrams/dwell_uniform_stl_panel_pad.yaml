# dwell_uniform_stl_panel.yaml's plan with a compliant pad under the tool (station.tool:
# the block's collision geometry a compliant hydroelastic body of 20 kPa instead of the
# rigid face). The rigid 43 mm face bears on the panel's crests (its waves up to a
# millimetre under the face) and leaves the troughs: 35 % non-uniformity at a constant
# 15 N, about 40 % with the plan, which presses along the path, not across the face. The
# pad sinks about 2 mm at 15 N (5 mm · p / E, drake_polish.station_tool) and follows the
# waves; its rim gives too (its footprint tapers over its outer 4-5 mm), so the passes
# overlap (40.7 mm apart, near the footprint's 40.2 mm width at half depth: drake-polish
# tif) and the region is 2.5 mm inside the face's reach, where the rim leaves the outermost
# cells short (docs/parts.md, "A compliant pad"). Everything else as
# dwell_uniform_stl_panel.yaml.
kind: polishing
name: dwell_uniform_stl_panel_pad
description: >-
  dwell_uniform_stl_panel with a compliant pad under the tool (hydroelastic modulus 20 kPa,
  station.tool.pad_modulus) in place of the rigid face, its passes 40.7 mm apart: a uniform
  0.4 µm over a 160 mm square of the wavy STL panel, three iterations; discrete ASG.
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
  tool: {pad_modulus: 2.0e4}   # a soft pad: sinks about 2 mm at 15 N (drake_polish.station_tool)
reference:
  shape: raster
  spacing: 0.043   # at most the face: the margin makes it four passes 40.7 mm apart on the surface
  angle_deg: 0.0
  margin: 0.119
  speed: 0.02
  hold_at_end: 0.5   # the run ends half a second after its path
process:
  region_margin: 0.100   # 2.5 mm inside the face's reach: 0.119 - 0.0215 + 0.0025
  target: {depth_um: 0.4}
  plan:
    kind: dwell
    lever: force
    iterations: 3
    force: {min: 6.0, max: 18.0, rate_max: 10.0}   # max: the pad sinks 2.8 of its 5 mm (it carries 29 N)
    regularization: 0.001
