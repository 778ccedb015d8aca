# A part that is not level: the plate rests tilted by 15 deg about the diagonal (roll 10.6,
# pitch -10.6 deg about the point under the tool) from the start, and stays so. The tool
# starts perpendicular to the table, so it lands on an edge of its face: the approach
# aligns it (a light press of 0.3 Fz,ref while the face turns toward the torque, Level 1's
# level1.align_* settings) and the sliding mode engages once the face is flat. Then the
# circle of the comparison, 30 s, discrete ASG as in comparison_asg.yaml.
kind: polishing
name: tilted_start
description: >-
  The plate tilted 15 deg (about its diagonal) from the start: the approach aligns the tool
  before Level 1 engages; discrete ASG (M5 on each weight, mu = 0.02, relaxed to two
  samples).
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
  plate_support:
    keyframes:
      - {time: 0.0, rpy_deg: [10.6, -10.6, 0.0]}
phases:
  - {name: polishing, t0: 8.0, t1: 30.0}
