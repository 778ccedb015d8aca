# The station the identification fitted to the real Sawyer (docs/identification.md): the
# best feasible trial (32 of 40) of `drake-polish tune identify_sawyer_wide`, its values
# rounded to three figures. A CANDIDATE, NOT AN IDENTIFICATION: under the authors' SMC it
# is as rough as the recording (Fz standard deviation 4.4 N against 3.2 N, 82 % of it at
# 0.5-2 Hz against 64 %) and their PID stays calm on it (0.17 N against 0.10 N, with the
# PID's z gains fitted too: theirs are not published), but its largest line is at 1.9 Hz
# (recorded 0.83 Hz) and it has too little variance below 0.5 Hz (6 % against 14 %); its
# servo is seven times slower than the paper's f_RC and its sensor noise four times what
# the real sensor shows before contact.
#
#   station:
#     profile: sawyer_identified      # in a scenario: these values under its own
kind: station
name: sawyer_identified
description: >-
  Two control periods of link delay, 8940 N·m/rad series springs in every joint, a 4.1 Hz
  joint servo, seven times the nominal sensor noise and a 1.67e4 N/m table: the candidate
  fitted to the authors' SMC and PID recordings.
source: >-
  results/identify_sawyer_wide (40 trials, TPE, seed 0), trial 32: delay 2, stiffness 8935,
  noise 0.2103, servo 4.143, table 16720 (and the PID's kp_z 0.001022, ki_z 0.001363, not
  part of the station); fitted to sento86/sawyer_ws real_SMC.bag and real_PID.bag.
station:
  servo:
    joint_stiffness: [8940.0]
    bandwidth_hz: [4.14]
  sensor:
    force_noise_std: 0.21
  plate_support:
    table_stiffness: 16700.0
faults:
  communication_delay_samples: 2
