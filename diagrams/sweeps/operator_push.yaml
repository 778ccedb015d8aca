# An operator pushing the plate 40 mm across the table while the tool circles, at 10, 30
# and 100 mm/s (no figure was found for pushing a sheet under a pressing tool; a hand
# moving a glass peaks at 660-720 mm/s), for FSG, M5 and the PI baseline: the first 24 s
# of the comparison, the push from 12 s; 24 s, so that the comparison's lift at 25 s is
# left out (phases: before, during and after the push).
kind: sweep
name: operator_push
description: >-
  The plate pushed 40 mm in its plane at 10, 30 or 100 mm/s from 12 s; FSG, M5 and PI.
base: comparison_asg
overrides:
  duration: 24
  phases:
    - {name: before, t0: 0.0, t1: 12.0}
    - {name: pushed, t0: 12.0, t1: 17.0}
    - {name: after, t0: 17.0, t1: 24.0}
axes:
  law:
    FSG: {controller: {switching_gain: {law: FSG}}}
    M5: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
    PI: {controller: {force_law: pi}}
  push:
    none: {station: {plate_support: {push: {speed: 0.0}}}}
    10 mm/s: {station: {plate_support: {push: {speed: 0.01, direction_deg: 45.0, t0: 12.0, t1: 16.0}}}}
    30 mm/s: {station: {plate_support: {push: {speed: 0.03, direction_deg: 45.0, t0: 12.0, t1: 13.333}}}}
    100 mm/s: {station: {plate_support: {push: {speed: 0.1, direction_deg: 45.0, t0: 12.0, t1: 12.4}}}}
