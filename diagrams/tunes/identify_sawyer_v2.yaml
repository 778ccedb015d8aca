# Identification v2 against the real Sawyer (docs/identification.md, "Identification v2"):
# the mechanism the first studies lacked (Coulomb friction with stiction in each joint, on
# the link side of its series spring; the sensor's 100 Hz stream held into the 50 Hz loop),
# every parameter in a physical range with its source:
#   * friction 0-10 N·m on every joint (Rethink's robot description: friction="5.0");
#   * stiction ratio 1-2 (break-away over running friction; no value for Sawyer is
#     published: an assumption);
#   * series springs 2e3-3e4 N·m/rad (no spring constant is published: an assumption);
#   * servo bandwidth 10-60 Hz (the paper estimates f_RC ~ 30 Hz);
#   * link delay 0-1 control period (Intera's command path is about 4 ms, and the authors'
#     script reads the newest wrench and commands in the same tick);
#   * sensor noise 0.034-0.077 N per 10 ms sample (x1.5 either way of real_SMC's 0.051 N
#     before contact; the other recordings show 0.036-0.055 N).
# The objective matches the SMC run's statistics to real_SMC's at their corrected values
# (the recording's mean rate, read as the 50 Hz loop read it: scripts/real_sawyer_bag.py),
# plus the peak's share and the tail ratio (the skew as a positive ratio); the constraint
# keeps the PID run (the shipped authors_pid.yaml's gains: the design rule) calm as the
# recording is (Fz std and its 0.5-2 Hz RMS within x2 of real_PID's).
kind: tune
name: identify_sawyer_v2
description: >-
  Joint friction, stiction, series springs, servo bandwidth, link delay and sensor noise,
  each in its physical range, fitted to real_SMC with real_PID as a constraint.
base: ../authors_smc.yaml
overrides:
  station:
    sensor: {stream_rate_hz: 100.0, noise_sample_period: 0.01}
cases:
  law:
    SMC: {}
    PID: {controller: {force_law: pi}, reference: {shape: point}}
parameters:
  friction: {path: station.servo.joint_friction, low: 0.0, high: 10.0, list: true}
  stiction: {path: station.servo.stiction_ratio, low: 1.0, high: 2.0}
  stiffness: {path: station.servo.joint_stiffness, low: 2000, high: 30000, log: true,
              list: true}
  servo: {path: station.servo.bandwidth_hz, low: 10, high: 60, log: true, list: true}
  delay: {path: faults.communication_delay_samples, low: 0, high: 1, int: true}
  noise: {path: station.sensor.force_noise_std, low: 0.034, high: 0.077, log: true}
objectives:
  - case: SMC
    match:
      phase.steady.fz_std_N: 3.248
      phase.steady.fz_power_0.1_0.5: 0.128
      phase.steady.fz_power_0.5_2: 0.646
      phase.steady.fz_power_2_10: 0.127
      phase.steady.fz_peak_hz: 0.825
      phase.steady.fxy_std_N: 2.959
      phase.steady.fz_peak_share: 0.210
      phase.steady.fz_tail_ratio: 1.406
constraints:
  - {metric: phase.steady.fz_std_N, min: 0.050, max: 0.200, case: PID}
  - {metric: phase.steady.fz_rms_0.5_2_N, min: 0.009, max: 0.036, case: PID}
sampler: tpe
trials: 40
seed: 0
