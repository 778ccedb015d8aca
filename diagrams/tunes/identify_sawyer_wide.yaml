# Superseded by identify_sawyer_v2.yaml. Its targets are real_SMC's statistics as the
# first version of scripts/real_sawyer_bag.py counted them (the median rate, whole bins:
# 0.1-0.5 Hz 0.141, a bin-edge artefact); kept as the first studies ran them.
# Identification against the real robot, the second study (docs/identification.md): the
# first (identify_sawyer.yaml: servo 5-30 Hz, the PID at the design rule's gains) left the
# SMC run 4.4 times calmer than the recording. Two of its assumptions were the
# identification's own, not facts: the servo's range (the paper's f_RC ~ 30 Hz was never
# measured on the robot) and the PID's gains (not published). Here the servo may be as slow
# as 1 Hz, and the PID's force gains on z are unknowns too (Kp, Ki from a tenth of the
# design rule's to it; its torque rows keep the design rule's). Everything else as in
# identify_sawyer.yaml: the same cases, objective, constraint and other ranges.
kind: tune
name: identify_sawyer_wide
description: >-
  As identify_sawyer, with the servo's bandwidth from 1 Hz and the PID's z gains (not
  published) as unknowns from a tenth of the design rule's to it.
base: ../authors_smc.yaml
# The PI's design-rule gains on the authors' Kc, written out so that z's can vary (only the
# PID case uses them).
overrides:
  controller: {pi: {kp: [0.00296, 1.486, 1.486], ki: [0.00988, 3.811, 3.811]}}
cases:
  law:
    SMC: {}
    PID: {controller: {force_law: pi}, reference: {shape: point}}
parameters:
  delay: {path: faults.communication_delay_samples, low: 0, high: 2, int: true}
  stiffness: {path: station.servo.joint_stiffness, low: 300, high: 30000, log: true,
              list: true}
  noise: {path: station.sensor.force_noise_std, low: 0.01, high: 0.3, log: true}
  servo: {path: station.servo.bandwidth_hz, low: 1, high: 30, log: true, list: true}
  table: {path: station.plate_support.table_stiffness, low: 2000, high: 50000, log: true}
  pid_kp_z: {path: "controller.pi.kp[0]", low: 0.000296, high: 0.00296, log: true}
  pid_ki_z: {path: "controller.pi.ki[0]", low: 0.000988, high: 0.00988, log: true}
objectives:
  - case: SMC
    match:
      phase.steady.fz_std_N: 3.23
      phase.steady.fz_power_0.1_0.5: 0.141
      phase.steady.fz_power_0.5_2: 0.636
      phase.steady.fz_power_2_10: 0.124
      phase.steady.fz_peak_hz: 0.833
      phase.steady.fxy_std_N: 2.95
constraints:
  - {metric: phase.steady.fz_std_N, min: 0.05, max: 0.20, case: PID}
sampler: tpe
trials: 60
seed: 0
