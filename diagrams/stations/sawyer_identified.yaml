# The station identification v2 fitted to the real Sawyer (docs/identification.md): the best
# trial (2 of 30) of `drake-polish tune identify_sawyer_v2`, its values to three figures,
# every one in its documented physical range. NOT AN IDENTIFICATION: it fails two of the
# checks that would make one. Under the authors' SMC it is rough at the recording's
# frequency and shape (its line at 0.99 Hz against 0.83 Hz, 73 % of its variance at 0.5-2 Hz
# against 65 %, skew -0.23 against -0.47) but with 58 % of the recording's spread (Fz std
# 1.89 N against 3.25 N). The authors' PID (the design rule's gains) hunts on its friction
# at 1.05 Hz (1.88 N against 0.10 N), and FSG with §8.1's gains loses the contact within 7 s
# of the comparison (ASG completes the 100 s).
#
#   station:
#     profile: sawyer_identified      # in a scenario: these values under its own
kind: station
name: sawyer_identified
description: >-
  Coulomb friction of 5.68 N·m (break-away 1.93 times) behind 2424 N·m/rad series springs
  in every joint, an 11.7 Hz joint servo, no link delay, the sensor's 100 Hz stream at
  0.067 N per sample: the best physical station fitted to the authors' SMC recording.
source: >-
  results/identify_sawyer_v2 (30 trials, TPE, seed 0), trial 2: friction 5.6804, stiction
  1.9256, stiffness 2424.2, servo 11.69, delay 0, noise 0.0672; fitted to sento86/sawyer_ws
  real_SMC.bag with real_PID.bag as a constraint that no trial met.
station:
  servo:
    joint_friction: [5.68]
    stiction_ratio: 1.93
    joint_stiffness: [2424.0]
    bandwidth_hz: [11.7]
  sensor:
    stream_rate_hz: 100.0
    force_noise_std: 0.0672
    noise_sample_period: 0.01
