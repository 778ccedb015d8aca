# How fast the hand drifts, at a fixed 20 mm: the drift's band 0.1, 0.2 or 0.5 Hz (the
# disturbance map's 0.5 Hz; 98.9 % of a held hand's motion lies below 2 Hz, Riviere et al.
# 1997). The sheet under the tool gives way at a speed that grows with both the amplitude
# and the band, and a fixed gain's authority W_z*u+ is a speed: the band moves where FSG
# fails. FSG, the paper's M5 and M5 fast up, on hand_held, three seeds.
kind: sweep
name: hand_drift_band
description: >-
  FSG, M5 (relaxed to 2 samples) and M5 fast up on the corner held by a hand drifting by
  20 mm in a band of 0.1, 0.2 or 0.5 Hz, three seeds.
base: hand_held
overrides:
  station: {plate_support: {hand: {drift_amplitude: 0.02}}}
axes:
  law:
    FSG: {controller: {switching_gain: {law: FSG}}}
    M5: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
    M5 fast up: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, mu_up: 0.2, relax_samples: 2}}}
  band_hz: {path: station.plate_support.hand.drift_bandwidth_hz, values: [0.1, 0.2, 0.5]}
  seed: {path: seed, values: [1, 2, 3]}
map: {kind: disturbance, axis: band_hz, phase: held}
