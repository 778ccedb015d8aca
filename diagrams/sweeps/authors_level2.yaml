# The two ways the authors' Level 2 (TCST17.py, read, not copied) differs from
# authors_smc.yaml, one at a time and together, on the nominal and the identified station
# (docs/identification.md, "The authors' Level 2, measured"): the relay term 0.01·sign(ė +
# (Kp/Kpd)·e) on the tracked rows (their Kp, Kpd: K_T,p, K_T,v here), and all six rows of
# J tracked. The six rows here hold z, roll and pitch at the start pose; the script zeroes
# those rows' errors in contact, which no key expresses (the docs say what that gave). The
# SMC run is compared with real_SMC; the PID run (a press at a fixed point, with the same
# Level 2: whether their PID had it is not known) with real_PID, which must stay calm.
# Three seeds of the sensor noise: on the identified station one seed's statistics are not
# the station's (the joints stick and slip).
kind: sweep
name: authors_level2
description: >-
  The authors' SMC and PID runs with their Level 2's relay term and six tracked rows, on the
  nominal and the identified station, over three seeds.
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
  seed: {path: seed, values: [1, 2, 3]}
