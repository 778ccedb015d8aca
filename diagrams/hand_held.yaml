# The robustness maps' base experiment: the Section 8.2 set-up made shorter and harder in
# the way a real hand is. The tool engages at Fz,ref = -15 N and circles (radius 80 mm,
# period 10 s) on the plate lying on the table for 14 s (a calm phase in which an adaptive
# gain settles), then a hand lifts the corner at (+0.2, +0.2) m by 0.1 m in 1 s and holds
# it to the end. The hand's own motion while it holds the corner
# (station.plate_support.hand: a seeded band-limited drift, a sinusoid) is 0 here: the
# sweeps set it. Discrete ASG as in Section 8.1.
kind: polishing
name: hand_held
description: >-
  The plate on the table for 14 s, then its corner held 0.1 m up by a hand (whose motion
  the sweeps set); discrete ASG (M5 on each weight, mu = 0.02, relaxed to two samples).
seed: 1
duration: 40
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
      - {time: 0.0, lift: 0.0}
      - {time: 14.0, lift: 0.0}
      - {time: 15.0, lift: 0.1}
    hand:
      drift_amplitude: 0.0
      drift_bandwidth_hz: 0.5
phases:
  - {name: supported, t0: 0.0, t1: 14.0}
  - {name: held, t0: 16.0, t1: 40.0}
