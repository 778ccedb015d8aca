"""Writes models/parts/wavy_panel_mm.stl: an example of a user's part as CAD exports it.

A closed solid panel, 360 x 360 mm and 15 mm thick, its top a gentle wave
z = 8 sin(2π x/300) cos(2π y/360) mm (slopes up to 9.6°), in millimetres and in the CAD
model's own frame: its corner at (1000, 500, 250) mm, not at the origin. The scenario that
uses it (diagrams/raster_stl_panel.yaml) sets station.part.scale: 0.001 and a pose that
puts the top's centre at the part frame's origin. Run `python scripts/make_example_parts.py`
to write it again (deterministic).
"""

from pathlib import Path

import numpy as np
import trimesh

SIDE, THICKNESS, GRID = 360.0, 15.0, 8.0      # mm
CORNER = np.array([1000.0, 500.0, 250.0])     # mm, the CAD frame's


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


def main():
    out = Path(__file__).resolve().parents[1] / "models" / "parts" / "wavy_panel_mm.stl"
    mesh = panel()
    assert mesh.is_watertight, "the panel must be a closed solid"
    mesh.export(out)
    print(f"{out}: {len(mesh.faces)} triangles, closed, bounds (mm) {mesh.bounds.tolist()}")


if __name__ == "__main__":
    main()
