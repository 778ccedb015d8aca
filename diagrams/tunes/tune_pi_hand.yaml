# The PI baseline's two gains along the tool axis (Kp, Ki of z), tuned on the same
# drifting-hand map as tune_m5_hand.yaml; the torque rows keep the design rule's gains. The
# design rule (a double pole at 1/Kc on the press-test stiffness) gives Kp = 0.002963
# (m/s)/N, Ki = 0.009877 (m/s²)/N: the baseline to beat.
kind: tune
name: tune_pi_hand
description: >-
  The PI force loop's Kp and Ki along z tuned for the worst force error under a drifting
  hand (10-30 mm, two seeds), a_z RMS at most 0.3 m/s².
base: ../hand_held.yaml
overrides:
  duration: 40
  controller:
    force_law: pi
    pi: {kp: [0.002963, 1.932, 1.932], ki: [0.009877, 6.441, 6.441]}
cases:
  drift_m: {path: station.plate_support.hand.drift_amplitude, values: [0.01, 0.02, 0.03]}
  seed: {path: seed, values: [1, 2]}
parameters:
  kp_z: {path: "controller.pi.kp[0]", low: 0.0003, high: 0.03, log: true}
  ki_z: {path: "controller.pi.ki[0]", low: 0.001, high: 0.3, log: true}
objectives:
  - {metric: phase.held.force_rms_error_N, direction: minimize, combine: max}
constraints:
  # At most 0.3 m/s², M5 fast up's under this hand (0.16-0.30): no rougher than the
  # robustness map's best variant. The first bound, 0.03, was below every law that holds
  # the force here (FSG 0.05-0.06, M5 0.03-0.07): 16 trials of M5, none feasible.
  - {metric: accel_z_rms, max: 0.3, combine: mean}
sampler: tpe
trials: 8   # what docs/tuning.md ran (18 min on two workers beside other work)
seed: 0
