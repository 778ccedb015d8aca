# How fast the hand raises the corner: 0.1 m in 5 s, 1 s (the comparison's) and 0.2 s
# (a minimum-jerk lift of 0.1 m in 2 s peaks at 94 mm/s; a hand moving a glass peaks at
# 660-720 mm/s), for FSG, M5 and the PI baseline, on hand_held (no drift).
kind: sweep
name: lift_rate
description: >-
  The corner lifted 0.1 m in 5 s, 1 s or 0.2 s after 14 s on the table; FSG, M5 and PI.
base: hand_held
axes:
  law:
    FSG: {controller: {switching_gain: {law: FSG}}}
    M5: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
    PI: {controller: {force_law: pi}}
  lift:
    "0.02 m/s": {station: {plate_support: {keyframes: [{time: 0.0, lift: 0.0}, {time: 14.0, lift: 0.0}, {time: 19.0, lift: 0.1}]}}}
    "0.1 m/s": {station: {plate_support: {keyframes: [{time: 0.0, lift: 0.0}, {time: 14.0, lift: 0.0}, {time: 15.0, lift: 0.1}]}}}
    "0.5 m/s": {station: {plate_support: {keyframes: [{time: 0.0, lift: 0.0}, {time: 14.0, lift: 0.0}, {time: 14.2, lift: 0.1}]}}}
