# Improving on the paper (robustness maps, question 3): adaptive laws that do not let the
# gain collapse in calm, on the disturbance map of hand_disturbance.yaml. The paper's M5
# (relaxed to 2 samples) lowers W_z toward 0 on the table and can raise it only by
# mu*Ts per tick when the hand starts to drift. Variants:
#   M5 floor    M5 never below W_z = 0.005 (half the paper's start): a safety net.
#   M5 fast up  M5 that rises ten times faster than it falls (mu_up = 0.2): recovers in
#               0.05 s what it lowered in 0.5 s.
#   EQ          the equivalent-control adaptation (Utkin and Poznyak 2013): the gain held at
#               1/alpha = 2 times the low-passed switching action (tau = 0.1 s, five
#               ticks: longer than the switching, shorter than the hand), floor 0.25 W0.
kind: sweep
name: asg_variants
description: >-
  FSG, the paper's M5, M5 with a floor, M5 fast up / slow down, and the equivalent-control
  law EQ on the corner held by a drifting hand: 0 to 40 mm, three seeds.
base: hand_held
axes:
  law:
    FSG: {controller: {switching_gain: {law: FSG}}}
    M5: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
    M5 floor: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2, lower_bound: 0.005}}}
    M5 fast up: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, mu_up: 0.2, relax_samples: 2}}}
    EQ: {controller: {switching_gain: {law: EQ, adapt: weights, eq_time_constant: 0.1, eq_alpha: 0.5, eq_margin: 0.25}}}
  drift_m: {path: station.plate_support.hand.drift_amplitude, values: [0.0, 0.01, 0.02, 0.03, 0.04]}
  seed: {path: seed, values: [1, 2, 3]}
map: {kind: disturbance, axis: drift_m, phase: held}
