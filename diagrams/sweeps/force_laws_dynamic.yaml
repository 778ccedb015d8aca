# Every force law on dynamic: the sliding mode with the fixed (FSG) and the adaptive (ASG)
# switching gain, and the baselines (admittance, PI, impedance) with their gains by the
# design rule. Everything else is the shipped scenario's.
kind: sweep
name: force_laws_dynamic
description: >-
  The five force laws on Section 8.3's dynamic experiment (the plate lifted, moved, tilted by up to 15 deg, softened and stiffened).
base: dynamic
axes:
  law:
    FSG: {controller: {force_law: sliding_mode, switching_gain: {law: FSG}}}
    ASG: {controller: {force_law: sliding_mode, switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
    admittance: {controller: {force_law: admittance}}
    PI: {controller: {force_law: pi}}
    impedance: {controller: {force_law: impedance}}
