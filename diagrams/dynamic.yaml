# Section 8.3, dynamic experiment (Figs. 9-12): while the tool circles (radius 80 mm, period
# 10 s) the plate is lifted 30 mm off the table at 3 mm/s (held in the air, as in the
# paper's video), moved, tilted by up to ±15 deg about both horizontal axes and made softer
# and stiffer, by a support that rotates about the plate's centre; then laid back on the
# table. Lifted first so that the wrist stays clear of the table where the tilt lowers the
# tool's point (80 mm · sin 15 deg = 21 mm); the plate's own edges may still dip into the
# table in the recording (the contact model ignores the table for the plate).
# Discrete ASG as in Section 8.1.
kind: polishing
name: dynamic
description: >-
  Section 8.3: the plate's position, orientation (tilts of ±15 deg) and stiffness change
  during the circle; discrete ASG (M5 on each weight, mu = 0.02, relaxed to two samples).
seed: 2
duration: 80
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
      - {time: 5.0}
      - {time: 15.0, offset: [0.0, 0.0, 0.03]}
      - {time: 20.0, offset: [0.0, 0.0, 0.035], rpy_deg: [15.0, 0.0, 0.0], stiffness_scale: 0.5}
      - {time: 25.0, offset: [0.0, 0.0, 0.035], rpy_deg: [15.0, 0.0, 0.0], stiffness_scale: 0.5}
      - {time: 30.0, offset: [0.02, 0.0, 0.03], rpy_deg: [-15.0, 10.0, 0.0], stiffness_scale: 1.0}
      - {time: 35.0, offset: [0.02, 0.0, 0.03], rpy_deg: [-15.0, 10.0, 0.0], stiffness_scale: 1.0}
      - {time: 40.0, offset: [0.0, -0.02, 0.025], rpy_deg: [0.0, -15.0, 0.0], stiffness_scale: 2.0}
      - {time: 45.0, offset: [0.0, -0.02, 0.025], rpy_deg: [0.0, -15.0, 0.0], stiffness_scale: 2.0}
      - {time: 50.0, offset: [0.0, 0.0, 0.03], rpy_deg: [10.0, 15.0, 0.0], stiffness_scale: 0.7}
      - {time: 55.0, offset: [0.0, 0.0, 0.03], rpy_deg: [10.0, 15.0, 0.0], stiffness_scale: 0.7}
      - {time: 60.0, offset: [0.0, 0.0, 0.03]}
      - {time: 70.0}
phases:
  - {name: resting, t0: 0.0, t1: 5.0}
  - {name: moving, t0: 5.0, t1: 70.0}
  - {name: resting again, t0: 70.0, t1: 80.0}
