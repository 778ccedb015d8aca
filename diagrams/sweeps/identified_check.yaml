# The identified station against the recordings (docs/identification.md): the authors' SMC
# and PID runs on the nominal and the identified station, and one diagnostic not used in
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
