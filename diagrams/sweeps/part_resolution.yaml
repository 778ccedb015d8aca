# The convergence of a curved part's generated mesh: curved_cylinder.yaml (radius 0.5 m)
# and the smallest cylinder of curved_parts (0.3 m) with the surface grid at 4 mm (the
# reference), 8, 12, 16 and 24 mm, over three seeds of the sensor noise (the sliding mode
# makes every run's details seed-dependent: a difference between grids means something only
# beyond the seeds' spread). 20 s each. What it found is the default grid's rule
# (drake_polish.part.PartConfig.grid_resolution: radius / 25, within 4-24 mm). The grids
# are square, as when the study was run: axial_resolution 4 mm is never finer than the
# grid across (PartConfig.grid_spacing), so along the axis the spacing is the same.
kind: sweep
name: part_resolution
description: >-
  curved_cylinder.yaml (R 0.5 and 0.3 m) with the part's surface grid at 4, 8, 12, 16 and
  24 mm, three seeds, 20 s.
base: curved_cylinder
overrides:
  duration: 20
  phases: [{name: polishing, t0: 8.0, t1: 20.0}]
  station: {part: {axial_resolution: 0.004}}
axes:
  radius: {path: station.part.radius, values: [0.5, 0.3]}
  resolution: {path: station.part.resolution, values: [0.004, 0.008, 0.012, 0.016, 0.024]}
  seed: {path: seed, values: [1, 2, 3]}
