# The identified station against the recordings (docs/identification.md): the authors' SMC
# and PID runs (the PID at the design rule's gains and at the gains the study fitted) on
# the nominal and the identified station, and one diagnostic not used in
# the fit: the SMC run with the circle turned in 2.4 s instead of 10.05 s (the recording's
# in-plane friction turns at 0.417 Hz, 2.4 s a turn, where the configured circle turns at
# 0.1 Hz: does a path that fast alone make Fz as rough as the recording?).
kind: sweep
name: identified_check
description: >-
  The authors' SMC (circle of 10.05 s, and of 2.4 s) and PID runs on the nominal and the
  identified station.
base: ../authors_smc.yaml
axes:
  station:
    nominal: {}
    identified: {station: {profile: sawyer_identified}}
  run:
    SMC: {}
    SMC, 2.4 s circle: {reference: {period: 2.4}}
    PID: {controller: {force_law: pi}, reference: {shape: point}}
    # the PID with the z gains identify_sawyer_wide fitted with the station (trial 32)
    PID, fitted gains: {controller: {force_law: pi, pi: {kp: [0.001022, 1.486, 1.486],
                                                         ki: [0.001363, 3.811, 3.811]}},
                        reference: {shape: point}}
