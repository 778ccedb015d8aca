# Faults the adaptive controller rides through: extra sensor noise, a bias and a slow drift,
# three short dropouts (the controller reads the last value for 2 ticks), one sample of
# communication delay, steps of the support's stiffness (x2 at 20 s, x0.5 at 30 s) and a
# sudden 3 mm displacement of the plate toward the tool at 40 s. The supervisor must not
# trip.
kind: polishing
name: faults_ride_through
description: >-
  Discrete ASG under sensor noise, bias, drift, dropouts, one sample of communication
  delay, stiffness steps and a sudden plate displacement.
seed: 4
duration: 50
controller:
  switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}
  level2:
    tracked_axes: [x, y, gamma]
faults:
  force_noise_std: 0.2
  torque_noise_std: 0.002
  bias: [0.2, -0.1, 0.5, 0.004, -0.004, 0.0]
  drift: [0.0, 0.0, 0.02, 0.0, 0.0, 0.0]
  drift_start: 10.0
  dropouts:
    - {t0: 12.0, t1: 12.04}
    - {t0: 24.5, t1: 24.54}
    - {t0: 36.1, t1: 36.14}
  communication_delay_samples: 1
station:
  plate_support:
    keyframes:
      - {time: 0.0, stiffness_scale: 1.0}
      - {time: 20.0, stiffness_scale: 1.0}
      - {time: 20.0, stiffness_scale: 2.0}
      - {time: 30.0, stiffness_scale: 2.0}
      - {time: 30.0, stiffness_scale: 0.5}
      - {time: 40.0, stiffness_scale: 0.5}
      - {time: 40.0, stiffness_scale: 0.5, offset: [0.0, 0.0, 0.003]}
phases:
  - {name: noise bias drift, t0: 0.0, t1: 20.0}
  - {name: stiffer, t0: 20.0, t1: 30.0}
  - {name: softer, t0: 30.0, t1: 40.0}
  - {name: displaced, t0: 40.0, t1: 50.0}
