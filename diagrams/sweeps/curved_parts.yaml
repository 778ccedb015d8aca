# Where the controller holds on curved parts: curved_cylinder.yaml's circle (radius 80 mm,
# 10 s per turn) on cylinders of radius 0.3, 0.5, 1 and 2 m (axis along x), sphere caps of
# 0.5 and 1 m and saddles of 0.6 and 1 m, and the 0.5 m cylinder tilted by 10 deg about y
# and moved by (30, -40) mm, discrete ASG; 20 s each. The smaller the radius,
# the faster the surface normal turns under the moving tool (v/R: 0.17 rad/s on 0.3 m).
# Two references: the flat plate itself (its compliant box) and a generated shell that is
# all but flat (a cylinder of 1 km): what the generated mesh costs, apart from curvature.
kind: sweep
name: curved_parts
description: >-
  curved_cylinder.yaml on the flat plate, a generated nearly flat shell (R 1 km), cylinders
  (R 0.3-2 m), sphere caps (0.5, 1 m) and saddles (0.6, 1 m), discrete ASG, 20 s.
base: curved_cylinder
overrides:
  duration: 20
  phases: [{name: polishing, t0: 8.0, t1: 20.0}]
axes:
  part:
    flat plate: {station: {part: {shape: flat}}}
    mesh, R 1 km: {station: {part: {shape: cylinder, radius: 1000.0}}}
    cylinder R 0.3: {station: {part: {shape: cylinder, radius: 0.3}}}
    cylinder R 0.5: {station: {part: {shape: cylinder, radius: 0.5}}}
    cylinder R 1: {station: {part: {shape: cylinder, radius: 1.0}}}
    cylinder R 2: {station: {part: {shape: cylinder, radius: 2.0}}}
    sphere R 0.5: {station: {part: {shape: sphere, radius: 0.5}}}
    sphere R 1: {station: {part: {shape: sphere, radius: 1.0}}}
    saddle R 0.6: {station: {part: {shape: saddle, radius: 0.6}}}
    saddle R 1: {station: {part: {shape: saddle, radius: 1.0}}}
    cylinder R 0.5, tilted 10 deg, moved: {station: {part: {shape: cylinder, radius: 0.5},
      plate_support: {keyframes: [{time: 0.0, offset: [0.03, -0.04, 0.0], rpy_deg: [0.0, 10.0, 0.0]}]}}}
