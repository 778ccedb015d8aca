# A uniform depth on the flat plate by a dwell plan of the feed (process.plan, lever feed)
# with an orbital pad: the pad on a circle of 2.5 mm radius at 6000 orbits a minute (a
# random-orbit sander's orbit, its spin left out; process.tool_motion), so that it slides
# at ω·e = 1.57 m/s whatever the feed and its removal per metre is k_p·F·v̄/v: the feed is
# the lever. The raster, region and loop as in dwell_uniform_flat.yaml (four passes 43 mm
# apart, a 172 mm square region, 20 mm/s at the path's ends, the leads and turns outside
# the region, three iterations each kept); the feed within 14-40 mm/s at 15 N. The model's
# depth at a constant 20 mm/s is about 37 µm (k_p·p·ω·e·side/v); the target, 32 µm, asks
# for a mean feed a little above it, so that the path keeps within 75 s. Each run ends
# half a second after the path (reference.hold_at_end): the orbiting pad held where the
# path ends would dig a spot there. Discrete ASG as in comparison_asg.yaml.
kind: polishing
name: dwell_uniform_orbital_flat
description: >-
  A uniform 32 µm over a 172 mm square of the flat plate by a dwell plan of the feed
  (14-40 mm/s at 15 N) with an orbital pad (6000 orbits/min, 2.5 mm) along a four-pass
  raster (43 mm apart), corrected in closed loop over three iterations; discrete ASG.
seed: 1
duration: 75
controller:
  switching_gain:
    law: M5
    adapt: weights
    mu: 0.02
    relax_samples: 2
    u_plus: 0.84
    weights: [0.01, 1.0, 1.0]
  level2:
    tracked_axes: [x, y, gamma]
station:
  start: {clearance: 0.01}
reference:
  shape: raster
  spacing: 0.043
  angle_deg: 0.0
  margin: 0.1355
  speed: 0.02
  hold_at_end: 0.5
process:
  tool_motion: {kind: orbital, rpm: 6000.0, eccentricity: 0.0025}
  target: {depth_um: 32.0}
  plan:
    kind: dwell
    lever: feed
    iterations: 3
    speed: {min: 0.014, max: 0.04}
    accel_max: 0.05
    regularization: 0.001
