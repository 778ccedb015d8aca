# The identified station against the recordings (docs/identification.md): the authors' SMC
# and PID runs (the PID at the design rule's gains, the shipped authors_pid.yaml's: one
# stated set) on the nominal and the identified station (station.profile:
# sawyer_identified). The SMC run is compared with real_SMC (fitted) and with TCST_real,
# real_TCST and real_sawyer (validation); the PID run with real_PID (the constraint) and
# PID_real (validation).
kind: sweep
name: identified_check
description: >-
  The authors' SMC and PID runs on the nominal and the identified station.
base: ../authors_smc.yaml
axes:
  station:
    nominal: {}
    identified: {station: {profile: sawyer_identified}}
  run:
    SMC: {}
    PID: {controller: {force_law: pi}, reference: {shape: point}}
