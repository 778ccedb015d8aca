# How much joint friction the authors' PID tolerates (docs/identification.md,
# "Identification v2"): their PID run (authors_pid.yaml, the design rule's gains, a press at
# a fixed point) and their SMC run with Coulomb friction of 0-5 N·m on every joint (break-
# away 1.5 times), the nominal 9e3 N·m/rad springs, the paper's 30 Hz servo, no link delay,
# the sensor's 100 Hz stream at real_SMC's pre-contact noise. On the robot the PID stays
# within 0.10 N (0.018 N at 0.5-2 Hz) and the SMC swings 3.2 N.
kind: sweep
name: identified_pid_friction
description: >-
  The authors' PID and SMC runs with joint friction from 0 to 5 N·m.
base: ../authors_pid.yaml
overrides:
  station:
    servo: {joint_stiffness: [9000.0], stiction_ratio: 1.5}
    sensor: {stream_rate_hz: 100.0, force_noise_std: 0.051, noise_sample_period: 0.01}
axes:
  friction:
    "0": {station: {servo: {joint_friction: [0.0]}}}
    "0.25": {station: {servo: {joint_friction: [0.25]}}}
    "1": {station: {servo: {joint_friction: [1.0]}}}
    "5": {station: {servo: {joint_friction: [5.0]}}}
  law:
    PID: {}
    SMC: {controller: {force_law: sliding_mode, switching_gain: {law: FSG, u_plus: 0.06,
                                                                 weights: [0.175, 1.04, 1.04]}},
          reference: {shape: circle, radius: 0.08, period: 10.05}}
