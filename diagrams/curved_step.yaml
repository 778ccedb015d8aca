# A CAD solid as a user's part: models/parts/cylinder_panel_mm.step, a block 360 x 360 mm
# whose top is a cylinder of radius 500 mm along x (as curved_cylinder's), in millimetres
# and off the origin (its corner at (1000, 500, 250) mm, the apex 80 mm above it; made by
# scripts/make_example_parts.py with gmsh's OpenCASCADE kernel). Read by the same kernel:
# station.part.scale takes the file's millimetres to metres and station.part.pose puts the
# apex (1180, 680, 330) mm at the part frame's origin, as for an STL; the worked faces are
# those facing the tool (the top's two faces, 3 and 4: `python3 -m drake_polish.part.cad
# FILE` lists them), resampled onto the grid the curvature needs within 0.1 mm of the
# file. The comparison's circle (radius 80 mm) across the curvature, the start computed
# 10 mm above the surface; discrete ASG as in comparison_asg.yaml.
kind: polishing
name: curved_step
description: >-
  A user's STEP solid in millimetres (a block with a cylindrical top, R 500 mm): the
  circle over it; discrete ASG (M5 on each weight, mu = 0.02, relaxed to two samples).
seed: 1
duration: 30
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
    file: ../models/parts/cylinder_panel_mm.step
    scale: 0.001
    pose: {xyz: [-1.18, -0.68, -0.33], rpy_deg: [0.0, 0.0, 0.0]}
  start: {clearance: 0.01}
phases:
  - {name: polishing, t0: 8.0, t1: 30.0}
