# Section 8.3, reorientation experiment (Fig. 13): the reference is one fixed 2D point (the
# plate's centre, under the tool at q0) while the plate tilts widely, to ±30 deg about
# both horizontal axes, about that point. The tool must stay perpendicular (Level 1's
# torque constraints). The support pivots about the tool's point at the table's height, so
# in the recording the plate's edges dip into the table: the contact model ignores the
# table for the plate, which the support holds.
kind: polishing
name: reorientation
description: >-
  Section 8.3: a fixed 2D reference point while the plate tilts to ±30 deg about both
  horizontal axes; discrete ASG (M5 on each weight, mu = 0.02, relaxed to two samples).
seed: 3
duration: 70
controller:
  switching_gain:
    law: M5
    adapt: weights
    mu: 0.02
    relax_samples: 2
  level2:
    tracked_axes: [x, y, gamma]
reference:
  shape: point
station:
  plate_support:
    keyframes:
      - {time: 0.0}
      - {time: 5.0}
      - {time: 13.0, rpy_deg: [30.0, 0.0, 0.0]}
      - {time: 15.0, rpy_deg: [30.0, 0.0, 0.0]}
      - {time: 29.0, rpy_deg: [-30.0, 0.0, 0.0]}
      - {time: 31.0, rpy_deg: [-30.0, 0.0, 0.0]}
      - {time: 37.0, rpy_deg: [0.0, 0.0, 0.0]}
      - {time: 45.0, rpy_deg: [0.0, 30.0, 0.0]}
      - {time: 47.0, rpy_deg: [0.0, 30.0, 0.0]}
      - {time: 59.0, rpy_deg: [20.0, -30.0, 0.0]}
      - {time: 61.0, rpy_deg: [20.0, -30.0, 0.0]}
      - {time: 67.0, rpy_deg: [0.0, 0.0, 0.0]}
phases:
  - {name: level, t0: 0.0, t1: 5.0}
  - {name: tilting, t0: 5.0, t1: 67.0}
