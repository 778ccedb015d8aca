# The hand sweep before the identification study (docs/identification.md, "Identification
# v2"): does Coulomb friction with stiction behind the series springs, with the paper's
# 30 Hz servo and at most one period of link delay, give the recording's regime (about 3 N
# at 0.83 Hz) under the authors' SMC? 20 s runs (the steady window 6-20 s), the sensor's
# 100 Hz stream at real_SMC's pre-contact noise (0.051 N per sample), the nominal 9e3 N·m/rad
# springs. Friction: 5 N·m on every joint (the robot description's value), or 10 N·m on
# the shoulder and elbow with 2 N·m on the wrist.
kind: sweep
name: identified_friction
description: >-
  The authors' SMC, 20 s, with joint friction, stiction, servo bandwidth and link delay
  by hand.
base: ../authors_smc.yaml
overrides:
  duration: 20
  phases:
    - {name: steady, t0: 6.0, t1: 20.0}
  station:
    servo: {joint_stiffness: [9000.0]}
    sensor: {stream_rate_hz: 100.0, force_noise_std: 0.051, noise_sample_period: 0.01}
axes:
  friction:
    f5: {station: {servo: {joint_friction: [5.0]}}}
    f10w2: {station: {servo: {joint_friction: [10.0, 10.0, 10.0, 10.0, 2.0, 2.0, 2.0]}}}
  stiction:
    s1: {station: {servo: {stiction_ratio: 1.0}}}
    s2: {station: {servo: {stiction_ratio: 2.0}}}
  servo:
    b30: {}
    b10: {station: {servo: {bandwidth_hz: [10.0]}}}
  delay:
    d0: {}
    d1: {faults: {communication_delay_samples: 1}}
