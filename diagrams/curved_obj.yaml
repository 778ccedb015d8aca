# A user's mesh of the flat plate's footprint: models/parts/wavy_surface.obj (400 x 400 mm,
# metres, apex at the origin; a dome falling 12 mm to troughs at the corners, slopes up to
# 5.4 deg; written by scripts/make_example_parts.py), turned into a compliant shell of the
# plate's stiffness. The comparison's circle (radius 80 mm, 10 s) over it, the start
# computed 10 mm above the surface; discrete ASG as in comparison_asg.yaml. With
# curved_cylinder and curved_saddle, what the performance bench runs beside the flat plate.
kind: polishing
name: curved_obj
description: >-
  A user's doubly curved .obj surface (400 x 400 mm): the circle over it; discrete ASG (M5
  on each weight, mu = 0.02, relaxed to two samples).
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
  part: {shape: mesh, file: ../models/parts/wavy_surface.obj}
  start: {clearance: 0.01}
phases:
  - {name: polishing, t0: 8.0, t1: 30.0}
