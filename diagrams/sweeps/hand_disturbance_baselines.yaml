# The disturbance map of hand_disturbance.yaml for the baseline force laws (admittance, PI,
# impedance; gains by the design rule): the same base, amplitudes and seeds, so the two
# sweeps' tables and maps read side by side.
kind: sweep
name: hand_disturbance_baselines
description: >-
  Admittance, PI and impedance on the corner held by a drifting hand: 0 to 40 mm, three
  seeds.
base: hand_held
axes:
  law:
    admittance: {controller: {force_law: admittance}}
    PI: {controller: {force_law: pi}}
    impedance: {controller: {force_law: impedance}}
  drift_m: {path: station.plate_support.hand.drift_amplitude, values: [0.0, 0.01, 0.02, 0.03, 0.04]}
  seed: {path: seed, values: [1, 2, 3]}
map: {kind: disturbance, axis: drift_m, phase: held}
