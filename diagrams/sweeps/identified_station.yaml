# The five force laws of Section 8.2's comparison on two stations: the nominal one and the
# station the identification study fitted to the real Sawyer (station.profile:
# sawyer_identified, diagrams/stations/sawyer_identified.yaml; docs/identification.md).
# The same scenario as `drake-polish run` (comparison_*.yaml: 100 s, the circle of 80 mm in
# 10 s, the corner lifted 0.1 m from 26 s to 70 s), the laws set as the comparison files set
# them.
kind: sweep
name: identified_station
description: >-
  FSG, ASG (M5), PI, admittance and impedance on the nominal and the identified station.
base: comparison_asg
axes:
  law:
    FSG: {controller: {switching_gain: {law: FSG}}}
    ASG: {}
    PI: {controller: {force_law: pi}}
    admittance: {controller: {force_law: admittance}}
    impedance: {controller: {force_law: impedance}}
  station:
    nominal: {}
    identified: {station: {profile: sawyer_identified}}
