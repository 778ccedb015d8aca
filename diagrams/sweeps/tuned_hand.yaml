# Study 1's check (docs/tuning.md): the tuned laws against the design rule's and the
# robustness map's best variant (M5 fast up) on cases the studies did not run. M5 tuned is
# tune_m5_hand's best trial (8), PI tuned tune_pi_hand's (6), their values to four
# figures; M5 and PI are the design rule's (hand_held's M5; the PI's gains as tune_pi_hand
# writes them).
kind: sweep
name: tuned_hand
description: >-
  The tuned M5 and PI against the design rule's and M5 fast up under the drifting hand, on
  seeds the studies did not use (3 and 4).
base: ../hand_held.yaml
axes:
  law:
    M5: {controller: {force_law: sliding_mode, switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2, weights: [0.01, 1.0, 1.0]}}}
    M5 fast up: {controller: {force_law: sliding_mode, switching_gain: {law: M5, adapt: weights, mu: 0.02, mu_up: 0.2, relax_samples: 2, weights: [0.01, 1.0, 1.0]}}}
    M5 tuned: {controller: {force_law: sliding_mode, switching_gain: {law: M5, adapt: weights, mu: 0.01634, mu_up: 0.1015, relax_samples: 1, weights: [0.0146, 1.0, 1.0]}}}
    PI: {controller: {force_law: pi, pi: {kp: [0.002963, 1.932, 1.932], ki: [0.009877, 6.441, 6.441]}}}
    PI tuned: {controller: {force_law: pi, pi: {kp: [0.004104, 1.932, 1.932], ki: [0.1963, 6.441, 6.441]}}}
  drift_m: {path: station.plate_support.hand.drift_amplitude, values: [0.01, 0.02, 0.03]}
  seed: {path: seed, values: [3, 4]}
map: {kind: disturbance, axis: drift_m, phase: held}
