"""Writes the example parts of models/parts/ (deterministic; run it to write them again):

* wavy_panel_mm.stl: a user's part as CAD exports it (below);
* cylinder_panel_mm.step: a CAD solid made with the CAD kernel (gmsh's OpenCASCADE), in
  millimetres and off the origin: a block 360 x 360 mm whose top is a cylinder of radius
  500 mm along x (a hood), 80 mm thick at its apex and 46.5 mm at its long edges, its
  corner at (1000, 500, 250) mm; the top is two faces (OpenCASCADE splits the cylinder at
  its seam, along the apex). diagrams/curved_step.yaml runs the circle on it with
  station.part.scale 0.001 and a pose that puts the apex at the part frame's origin;
* wavy_surface.obj: a doubly curved surface of the flat plate's footprint (400 x 400 mm),
  in metres with its apex at the origin, z = 6 cos(2π x/400) cos(2π y/400) - 6 mm (a dome
  falling to troughs at the corners, slopes up to 5.4°): the user mesh of
  diagrams/curved_obj.yaml and of the performance bench beside the generated parts.

wavy_panel_mm.stl:
A closed solid panel, 360 x 360 mm and 15 mm thick, its top a gentle wave
z = 8 sin(2π x/300) cos(2π y/360) mm (slopes up to 9.6°), in millimetres and in the CAD
model's own frame: its corner at (1000, 500, 250) mm, not at the origin. The scenario that
uses it (diagrams/raster_stl_panel.yaml) sets station.part.scale: 0.001 and a pose that
puts the top's centre at the part frame's origin. Run `python scripts/make_example_parts.py`
to write it again (deterministic).
"""

import re
from pathlib import Path

import numpy as np
import trimesh

SIDE, THICKNESS, GRID = 360.0, 15.0, 8.0      # mm
CORNER = np.array([1000.0, 500.0, 250.0])     # mm, the CAD frame's
STEP_RADIUS, STEP_APEX = 500.0, 80.0          # mm: the cylinder's radius, the apex's height


def top(x, y):
    return 8.0 * np.sin(2 * np.pi * x / 300.0) * np.cos(2 * np.pi * y / 360.0)


def panel() -> trimesh.Trimesh:
    n = int(round(SIDE / GRID)) + 1
    u = np.linspace(0.0, SIDE, n)
    X, Y = np.meshgrid(u, u)
    centre = SIDE / 2
    Z = THICKNESS + top(X - centre, Y - centre)
    upper = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    lower = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    vertices = np.vstack([upper, lower])
    faces = []
    for j in range(n - 1):
        for i in range(n - 1):
            a, b, c, d = j * n + i, j * n + i + 1, (j + 1) * n + i, (j + 1) * n + i + 1
            faces += [(a, b, d), (a, d, c)]                  # top, facing +z
            faces += [(a + n * n, d + n * n, b + n * n), (a + n * n, c + n * n, d + n * n)]
    ring = ([k for k in range(n)] + [k * n + n - 1 for k in range(1, n)]
            + [n * n - 1 - k for k in range(1, n)] + [(n - 1 - k) * n for k in range(1, n - 1)])
    for k in range(len(ring)):
        a, b = ring[k], ring[(k + 1) % len(ring)]
        faces += [(a, a + n * n, b), (b, a + n * n, b + n * n)]  # the side walls
    mesh = trimesh.Trimesh(vertices + CORNER, np.array(faces), process=True)
    mesh.fix_normals()
    return mesh


def surface_obj(side: float = 0.4, amplitude: float = 0.006, cell: float = 0.02) -> str:
    """The doubly curved surface as Wavefront OBJ text (metres, apex at the origin)."""
    n = int(round(side / cell)) + 1
    u = np.linspace(-side / 2, side / 2, n)
    X, Y = np.meshgrid(u, u)
    Z = amplitude * (np.cos(2 * np.pi * X / side) * np.cos(2 * np.pi * Y / side) - 1.0)
    lines = ["# drake_polish example part: scripts/make_example_parts.py"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in zip(X.ravel(), Y.ravel(), Z.ravel())]
    for j in range(n - 1):
        for i in range(n - 1):
            a, b, c, d = j * n + i + 1, j * n + i + 2, (j + 1) * n + i + 1, (j + 1) * n + i + 2
            lines += [f"f {a} {b} {d}", f"f {a} {d} {c}"]  # counter-clockwise from above
    return "\n".join(lines) + "\n"


def step_panel(out: Path):
    """The block with a cylindrical top as a STEP file (millimetres), its header's time
    fixed so that the file is the same at every run."""
    import gmsh
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setString("Geometry.OCCTargetUnit", "MM")  # the file in millimetres
        occ = gmsh.model.occ
        x0, y0, z0 = CORNER
        block = occ.addBox(x0, y0, z0, SIDE, SIDE, STEP_APEX + 10.0)
        axis_z = z0 + STEP_APEX - STEP_RADIUS
        cylinder = occ.addCylinder(x0 - 10.0, y0 + SIDE / 2, axis_z, SIDE + 20.0, 0, 0,
                                   STEP_RADIUS)
        occ.intersect([(3, block)], [(3, cylinder)])
        occ.synchronize()
        gmsh.write(str(out))
    finally:
        gmsh.finalize()
    text = re.sub(r"FILE_NAME\('([^']*)','[^']*'", r"FILE_NAME('\1','2026-01-01T00:00:00'",
                  out.read_text(), count=1)
    out.write_text(text)


def main():
    parts = Path(__file__).resolve().parents[1] / "models" / "parts"
    out = parts / "wavy_panel_mm.stl"
    mesh = panel()
    assert mesh.is_watertight, "the panel must be a closed solid"
    mesh.export(out)
    print(f"{out}: {len(mesh.faces)} triangles, closed, bounds (mm) {mesh.bounds.tolist()}")
    out = parts / "wavy_surface.obj"
    out.write_text(surface_obj())
    print(f"{out}: the doubly curved surface, 400 x 400 mm")
    out = parts / "cylinder_panel_mm.step"
    step_panel(out)
    print(f"{out}: the block with a cylindrical top (R {STEP_RADIUS:g} mm), STEP, millimetres")


if __name__ == "__main__":
    main()
