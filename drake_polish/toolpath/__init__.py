"""Tool paths that cover a part: raster, spiral, boundary and a user's own waypoints, laid
on the part's surface before a run (the reference's planned shapes).

Modules: geometry (polylines rounded, densified, lifted onto the surface), planners (the
four shapes in the part's x, y), plan (the scenario's path: timed, checked against the
arm's reach, handed to the reference), coverage (what the tool's face swept).
"""
