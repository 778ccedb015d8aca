# Section 8.2's comparison experiment with a baseline force law: admittance.
# The tool approaches the plate, engages at Fz,ref = -15 N, and follows a circle of radius
# 80 mm and period 10 s. The plate lies on the table for 0-25 s and from 80 s on; from 26 s
# to 70 s a hand holds the corner at (+0.2, +0.2) m of the plate 0.1 m above the table,
# and lowers it back between 70 and 80 s. Identical to comparison_fsg.yaml but for the
# force law (Level 1's rows, approach, engagement, Levels 2-3 and the supervisor are the same).
kind: polishing
name: comparison_admittance
description: >-
  Section 8.2 with the admittance baseline: a virtual mass-damper M a + D v = P e driven by the wrench error (FZI's cartesian_force_controller idea), gains by the design rule.
seed: 1
duration: 100
controller:
  force_law: admittance
  level2:
    # x, y and the rotation about the tool axis: Level 1 holds z, alpha and beta, and the
    # seventh joint's self-motion is left to Level 3.
    tracked_axes: [x, y, gamma]
station:
  plate_support:
    keyframes:
      - {time: 0.0, lift: 0.0}
      - {time: 25.0, lift: 0.0}
      - {time: 26.0, lift: 0.1}
      - {time: 70.0, lift: 0.1}
      - {time: 80.0, lift: 0.0}
phases:
  - {name: supported, t0: 0.0, t1: 25.0}
  - {name: corner lifted, t0: 26.0, t1: 70.0}
  - {name: supported again, t0: 80.0, t1: 100.0}
