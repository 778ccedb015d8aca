# The disturbance map's check on where the lift catches the tool: the same drifting hand,
# but on the Section 8.2 comparison (the corner raised 25-26 s, half a revolution later in
# the circle than hand_held's 14-15 s), for FSG and the paper's M5. In hand_held the lift
# itself throws FSG out of the sliding mode for 3-5 s; here it does not (the comparison).
kind: sweep
name: hand_disturbance_late_lift
description: >-
  FSG and M5 (relaxed to 2 samples) on the comparison's lift at 25-26 s with the hand's
  drift 0 to 30 mm while it holds the corner, three seeds; 50 s.
base: comparison_asg
overrides:
  duration: 50
  phases:
    - {name: supported, t0: 0.0, t1: 25.0}
    - {name: held, t0: 28.0, t1: 50.0}
  station: {plate_support: {hand: {drift_bandwidth_hz: 0.5}}}
axes:
  law:
    FSG: {controller: {switching_gain: {law: FSG}}}
    M5: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
  drift_m: {path: station.plate_support.hand.drift_amplitude, values: [0.0, 0.01, 0.02, 0.03]}
  seed: {path: seed, values: [1, 2, 3]}
map: {kind: disturbance, axis: drift_m, phase: held}
