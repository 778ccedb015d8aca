# The authors' Level 2 as their robot script has it (TCST17.py, read, not copied), piece by
# piece, on the nominal and the identified station (docs/identification.md, "The authors'
# Level 2"): the relay term 0.01·sign(ė + Kp/Kpd·e) on the tracked rows, and all six rows
# of J tracked (their z, roll and pitch rows; here held at the start pose, see the docs for
# how that differs from the script). The SMC run is compared with real_SMC; the PID run
# (a press at a fixed point, with the same Level 2: whether their PID had it is not known)
# with real_PID, which must stay calm.
kind: sweep
name: authors_level2
description: >-
  The authors' SMC and PID runs with their Level 2's relay term and six tracked rows, on the
  nominal and the identified station.
base: ../authors_smc.yaml
axes:
  station:
    nominal: {}
    identified: {station: {profile: sawyer_identified}}
  run:
    SMC: {}
    PID: {controller: {force_law: pi}, reference: {shape: point}}
  level2:
    shipped: {}
    relay: {controller: {level2: {relay: 0.01}}}
    six_rows: {controller: {level2: {tracked_axes: [x, y, z, alpha, beta, gamma]}}}
    both: {controller: {level2: {relay: 0.01, tracked_axes: [x, y, z, alpha, beta, gamma]}}}
