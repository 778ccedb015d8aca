# The part tilted 15 deg at the start in six directions (about x, about y, about both
# diagonals) and 7 deg (6 about x, -4 about y): the approach aligns the tool before Level 1
# engages (tilted_start.yaml), discrete ASG; 20 s each.
kind: sweep
name: tilted_starts
description: >-
  tilted_start.yaml with the plate tilted 15 deg in six directions and 7 deg, 20 s.
base: tilted_start
overrides:
  duration: 20
  phases: [{name: polishing, t0: 8.0, t1: 20.0}]
axes:
  tilt:
    roll +15: {station: {plate_support: {keyframes: [{time: 0.0, rpy_deg: [15.0, 0.0, 0.0]}]}}}
    roll -15: {station: {plate_support: {keyframes: [{time: 0.0, rpy_deg: [-15.0, 0.0, 0.0]}]}}}
    pitch +15: {station: {plate_support: {keyframes: [{time: 0.0, rpy_deg: [0.0, 15.0, 0.0]}]}}}
    pitch -15: {station: {plate_support: {keyframes: [{time: 0.0, rpy_deg: [0.0, -15.0, 0.0]}]}}}
    diagonal +15: {station: {plate_support: {keyframes: [{time: 0.0, rpy_deg: [10.6, -10.6, 0.0]}]}}}
    diagonal -15: {station: {plate_support: {keyframes: [{time: 0.0, rpy_deg: [-10.6, 10.6, 0.0]}]}}}
    7 deg: {station: {plate_support: {keyframes: [{time: 0.0, rpy_deg: [6.0, -4.0, 0.0]}]}}}
