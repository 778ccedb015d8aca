# Superseded by identify_sawyer_v2.yaml. Its targets are real_SMC's statistics as the
# first version of scripts/real_sawyer_bag.py counted them (the median rate, whole bins:
# 0.1-0.5 Hz 0.141, a bin-edge artefact); kept as the first studies ran them.
# Identification against the real robot (the second study): the station's unmodelled
# dynamics fitted so that the authors' experiment, simulated, has the statistics of their
# recordings (sento86/sawyer_ws; scripts/real_sawyer_bag.py reads them; docs/identification.md).
#
# Cases: their two real-robot runs, the same robot, sensor and 15 N reference:
#   SMC  diagrams/authors_smc.yaml (TCST17.py's FSG on an 80 mm circle), fitted to
#        real_SMC.bag's statistics over its steady contact, read as the 50 Hz loop saw them
#        (every other sample of the 100 Hz stream: the rate a run's log has);
#   PID  diagrams/authors_pid.yaml (the PI baseline at a fixed point: their PID's gains are
#        not published), which must stay calm like real_PID.bag: Fz standard deviation
#        within a factor of 2 of its 0.10 N (a constraint: a station rough under every law
#        is not identified).
# Parameters, each a station or link property the model has, in ranges of what is known:
#   delay       control periods between the command's computation and its arrival (their
#               loop has no delay compensation; the interface itself adds ~2.6 ms);
#   stiffness   a series spring per joint (Sawyer's SEAs; no spring constant is published):
#               300 N·m/rad puts 2.2e3 N/m at the tool (Intera's interaction defaults are
#               1.3e3 N/m), 3e4 is as rigid as the contact (1.9e5 N/m at the tool);
#   noise       the sensor's white noise per 2 ms sample: 0.03 N (nominal) reads 0.02 N
#               in a run's 50 Hz log; the real 0.04-0.05 N before contact is about 0.075;
#   servo       the joint servo's bandwidth, one value for all joints (nominal 23-30 Hz,
#               f_RC ≈ 30 Hz in the paper);
#   table       the sheet's support stiffness under the tool (nominal 5e3 N/m, a modelling
#               choice, not a measurement).
# Not modelled, so not fitted: joint Coulomb friction (the station has viscous damping
# only), the sensor's 100 Hz stream (the controller reads the plant-rate signal).
# One run takes ~15 s on an idle core (30 s simulated, real-time factor ~2): 60 trials of two
# runs take ~15 min on two workers, ~30 min on a loaded machine.
kind: tune
name: identify_sawyer
description: >-
  The station's delay, joint stiffness, sensor noise, servo bandwidth and table stiffness
  fitted to the real Sawyer's SMC recording (every statistic within a factor e^x: minimised),
  with the PID recording's calm as a constraint.
base: ../authors_smc.yaml
cases:
  law:
    SMC: {}
    PID: {controller: {force_law: pi}, reference: {shape: point}}
parameters:
  delay: {path: faults.communication_delay_samples, low: 0, high: 2, int: true}
  stiffness: {path: station.servo.joint_stiffness, low: 300, high: 30000, log: true,
              list: true}
  noise: {path: station.sensor.force_noise_std, low: 0.01, high: 0.3, log: true}
  servo: {path: station.servo.bandwidth_hz, low: 5, high: 30, log: true, list: true}
  table: {path: station.plate_support.table_stiffness, low: 2000, high: 50000, log: true}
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
