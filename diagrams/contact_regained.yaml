# A contact lost and regained: the plate drops 8 mm at 10 s (two keyframes at the same
# time make a step: the part slipping in its fixture), faster than any force law can
# follow. Level 1 disengages once |Fz| has stayed below 0.1 |Fz,ref| for three ticks, the
# approach takes the rows back (damped: every velocity it finds is brought to the approach
# speed along the tool axis, the orientation held) and the sliding mode re-engages at the
# next press; metrics.json counts it (`reengagements`), the plots mark it. The supervisor
# would stop the robot only if the re-engagement took longer than its reengage_time (3 s).
kind: polishing
name: contact_regained
description: >-
  The plate drops 8 mm at 10 s; Level 1 disengages, the approach returns and re-engages;
  discrete ASG (M5 on each weight, mu = 0.02, relaxed to two samples).
seed: 1
duration: 20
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
      - {time: 0.0}
      - {time: 10.0}
      - {time: 10.0, offset: [0.0, 0.0, -0.008]}
phases:
  - {name: before the drop, t0: 0.0, t1: 10.0}
  - {name: after the re-engagement, t0: 14.0, t1: 20.0}
