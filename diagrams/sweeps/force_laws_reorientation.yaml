# Every force law on reorientation: the sliding mode with the fixed (FSG) and the adaptive (ASG)
# switching gain, and the baselines (admittance, PI, impedance) with their gains by the
# design rule. Everything else is the shipped scenario's.
kind: sweep
name: force_laws_reorientation
description: >-
  The five force laws on Section 8.3's reorientation experiment (the plate tilting to 30 deg under a fixed point).
base: reorientation
axes:
  law:
    FSG: {controller: {force_law: sliding_mode, switching_gain: {law: FSG}}}
    ASG: {controller: {force_law: sliding_mode, switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
    admittance: {controller: {force_law: admittance}}
    PI: {controller: {force_law: pi}}
    impedance: {controller: {force_law: impedance}}
