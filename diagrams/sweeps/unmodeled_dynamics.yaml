# Unmodeled dynamics (robustness maps, question 2): what a real Sawyer and its interface
# add, on the Section 8.2 comparison shortened to 40 s (on the table to 25 s, the corner
# lifted 26-40 s), for FSG and ASG. This is identification, reported as such:
#   delay       communication delay of 0, 1, 2 control periods (the authors' loop sends
#               joint velocities over ROS/UDP with no delay compensation; the interface's
#               own latency is about 2.6 ms, the sensor stream 100 Hz with 4-16 ms jitter).
#   noise       the modelled sensor noise (0.03 N, 3e-4 N m per 2 ms sample, matching the
#               measured 0.05 N at 100 Hz before contact) and ten times it.
#   servo       the joint servo's bandwidth: 15 Hz on every joint, and the nominal 23-30 Hz
#               (f_RC of Section 8.1, 30 Hz on the shoulder and elbow).
#   compliance  Sawyer's series-elastic joints: rigid, 3000 and 1000 N m/rad per joint
#               (no published spring constant found: the tool-axis stiffness of the chain
#               drops from 1.5e6 to 2.2e4 and 7.3e3 N/m).
kind: sweep
name: unmodeled_dynamics
description: >-
  FSG and ASG on the first 40 s of the comparison under communication delay, sensor noise,
  servo bandwidth and series-elastic joint compliance.
base: comparison_asg
overrides:
  duration: 40
  phases:
    - {name: supported, t0: 0.0, t1: 25.0}
    - {name: corner lifted, t0: 26.0, t1: 40.0}
axes:
  law:
    FSG: {controller: {switching_gain: {law: FSG}}}
    ASG: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
  delay: {path: faults.communication_delay_samples, values: [0, 1, 2]}
  noise:
    1x: {station: {sensor: {force_noise_std: 0.03, torque_noise_std: 0.0003}}}
    10x: {station: {sensor: {force_noise_std: 0.3, torque_noise_std: 0.003}}}
  servo:
    15 Hz: {station: {servo: {bandwidth_hz: [15.0]}}}
    nominal: {station: {servo: {bandwidth_hz: [30.1, 30.1, 30.1, 30.3, 29.0, 27.4, 22.8]}}}
  joint_stiffness:
    rigid: {station: {servo: {joint_stiffness: []}}}
    "3000": {station: {servo: {joint_stiffness: [3000.0]}}}
    "1000": {station: {servo: {joint_stiffness: [1000.0]}}}
map:
  kind: unmodeled
  law_axis: law
  asg: ASG
  fsg: FSG
  resting_phase: supported
  lifted_phase: corner lifted
  resting_band: [0.005, 0.02]
  u_plus: 0.84
