# Gains against the design rule: the adaptive law M5 (relaxed, on each weight) tuned over
# the drifting-hand map: hand_held's corner held up with a drift of 10, 20 and 30 mm, two
# seeds each; the worst force RMS error while held, with the command's smoothness bounded
# (a_z RMS at most 0.3 m/s²: the constraint says why). The shipped M5 (mu = 0.02,
# mu_up = mu, two samples, W_z from 0.01) is the baseline; docs/tuning.md reports the tuned law on the map
# and on cases not used here (other seeds, dynamic, reorientation).
kind: tune
name: tune_m5_hand
description: >-
  M5's rates, relaxation and starting weight tuned for the worst force error under a
  drifting hand (10-30 mm, two seeds), a_z RMS at most 0.3 m/s².
base: ../hand_held.yaml
overrides: {duration: 40}
cases:
  drift_m: {path: station.plate_support.hand.drift_amplitude, values: [0.01, 0.02, 0.03]}
  seed: {path: seed, values: [1, 2]}
parameters:
  mu: {path: controller.switching_gain.mu, low: 0.002, high: 0.2, log: true}
  mu_up: {path: controller.switching_gain.mu_up, low: 0.002, high: 2.0, log: true}
  relax_samples: {path: controller.switching_gain.relax_samples, low: 1, high: 4, int: true}
  w_z: {path: "controller.switching_gain.weights[0]", low: 0.002, high: 0.05, log: true}
objectives:
  - {metric: phase.held.force_rms_error_N, direction: minimize, combine: max}
constraints:
  # At most 0.3 m/s², M5 fast up's under this hand (0.16-0.30): no rougher than the
  # robustness map's best variant. The first bound, 0.03, was below every law that holds
  # the force here (FSG 0.05-0.06, M5 0.03-0.07): 16 trials of M5, none feasible.
  - {metric: accel_z_rms, max: 0.3, combine: mean}
sampler: tpe
trials: 16  # what docs/tuning.md ran: 30 min on two workers beside other work
seed: 0
