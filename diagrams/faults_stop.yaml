# A fault the supervisor must stop the robot for: at 10 s the plate jumps 12 mm toward the
# tool (somebody pushes it up), the press rises past 3·|Fz,ref| = 45 N, and the supervisor
# ramps the command to zero within 0.3 s and backs the tool off along its axis.
kind: polishing
name: faults_stop
description: >-
  A sudden 12 mm displacement of the plate toward the tool at 10 s: the supervisor stops
  the robot on excessive force and retracts the tool.
seed: 5
duration: 20
controller:
  switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}
  level2:
    tracked_axes: [x, y, gamma]
station:
  plate_support:
    keyframes:
      - {time: 0.0}
      - {time: 10.0}
      - {time: 10.0, offset: [0.0, 0.0, 0.012]}
