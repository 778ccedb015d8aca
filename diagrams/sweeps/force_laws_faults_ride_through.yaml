# Every force law on faults_ride_through: the sliding mode with the fixed (FSG) and the adaptive (ASG)
# switching gain, and the baselines (admittance, PI, impedance) with their gains by the
# design rule. Everything else is the shipped scenario's.
kind: sweep
name: force_laws_faults_ride_through
description: >-
  The five force laws on the faults the adaptive controller rides through (noise, bias, drift, dropouts, a sample of delay, stiffness steps, a sudden 3 mm displacement).
base: faults_ride_through
axes:
  law:
    FSG: {controller: {force_law: sliding_mode, switching_gain: {law: FSG}}}
    ASG: {controller: {force_law: sliding_mode, switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
    admittance: {controller: {force_law: admittance}}
    PI: {controller: {force_law: pi}}
    impedance: {controller: {force_law: impedance}}
