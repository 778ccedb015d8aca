"""Meshes for the parts: the surface grid, the compliant shell of tetrahedra, the visual
sheet and its inertia, the model file, and the .vtk/.obj readers and writers.

Drake's compliant hydroelastic model needs a tetrahedral mesh whose interior vertices carry
the pressure: Drake sets each vertex's pressure to E·d/d_max, d its distance to the mesh's
boundary (geometry/proximity/make_mesh_field.cc). The shell is three vertex layers along the
surface normal, at 0, -depth/2 and -depth: the middle layer is the interior (d = depth/2 =
d_max), so the pressure rises as E·(penetration)/(depth/2), exactly the flat plate's
compliant box of the same depth (models/scene/plate.sdf). Each triangle of the top surface
makes a prism per layer, split into three tetrahedra by the order of its vertex indices
(every quad face shared by two prisms is split along the same diagonal, so the mesh is
conforming), each oriented to a positive volume.
"""

import math
from pathlib import Path

import numpy as np

SHEET_THICKNESS = 0.003  # the visual sheet (m), as the flat plate's
SHEET_DENSITY = 1200.0   # polycarbonate (kg/m³)
# The flat plate's contact properties (models/scene/plate.sdf), shared by every part.
CONTACT_PROPERTIES = {"hydroelastic_modulus": 2.7e5, "hunt_crossley_dissipation": 20.0,
                      "relaxation_time": 0.002, "mu_static": 0.3, "mu_dynamic": 0.25}


def vertex_normals(vertices, triangles) -> np.ndarray:
    """Area-weighted unit vertex normals of a triangle mesh (on the triangles' winding side)."""
    v, t = np.asarray(vertices, dtype=float), np.asarray(triangles, dtype=int)
    face = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])  # 2·area·normal
    normals = np.zeros_like(v)
    for k in range(3):
        np.add.at(normals, t[:, k], face)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return normals


def grid_surface(surface, resolution, edge_band: float = 0.0):
    """(vertices, triangles) of a structured grid over the surface's footprint, with
    counter-clockwise triangles seen from +z; with an edge_band, one more line of vertices
    that far inside each edge (where the grid's own line is farther in). resolution: the
    spacing (m), one value or (along x, along y).

    Why the band: Drake's pressure at a shell vertex is E·d/d_max, d its distance to the
    mesh's boundary, so the pressure falls to 0 at the part's side walls across the last
    row of cells. The flat plate's compliant box falls off over half its depth; a line at
    depth/2 from the edge gives a generated shell the same band, not a whole (coarse) cell:
    with 24 mm cells a tool 8.5 mm from a saddle's edge tilted 15° off the surface."""
    x0, x1, y0, y1 = surface.bounds
    rx, ry = (resolution, resolution) if np.isscalar(resolution) else resolution
    nx = max(2, int(math.ceil((x1 - x0) / rx))) + 1
    ny = max(2, int(math.ceil((y1 - y0) / ry))) + 1
    xs = _with_band(np.linspace(x0, x1, nx), edge_band)
    ys = _with_band(np.linspace(y0, y1, ny), edge_band)
    nx, ny = len(xs), len(ys)
    vertices = np.array([(x, y, surface.height(x, y)) for y in ys for x in xs])
    triangles = []
    for j in range(ny - 1):
        for i in range(nx - 1):
            a, b = j * nx + i, j * nx + i + 1
            c, d = a + nx, b + nx
            triangles += [(a, b, d), (a, d, c)]
    return vertices, np.array(triangles)


def _with_band(lines: np.ndarray, band: float) -> np.ndarray:
    """The grid lines with one added `band` inside each end, where the next line is farther."""
    if band <= 0 or len(lines) < 2:
        return lines
    extra = [v for v, inner in ((lines[0] + band, lines[1]), (lines[-1] - band, lines[-2]))
             if abs(inner - lines[0 if v < lines[len(lines) // 2] else -1]) > band + 1e-9]
    return np.unique(np.concatenate([lines, extra]))


def shell_tetrahedra(vertices, triangles, normals, depth: float):
    """(points, tetrahedra, inverted) of the shell: layers at 0, -depth/2, -depth along the
    normals, each prism split by its vertices' index order, every tetrahedron oriented to a
    positive volume. `triangles` must face +z (counter-clockwise seen from above). A prism
    that is not folded gives its three tetrahedra the sign set by whether sorting its
    triangle's vertices kept the winding; `inverted` counts those of the other sign (or
    none): the surface folds within `depth` of itself there."""
    v = np.asarray(vertices, dtype=float)
    n = len(v)
    points = np.vstack([v - k * 0.5 * depth * np.asarray(normals) for k in range(3)])
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    i, j, k = np.sort(t, axis=1).T
    t0, t1, t2 = t.T
    kept = (((i == t0) & (j == t1) & (k == t2)) | ((i == t1) & (j == t2) & (k == t0))
            | ((i == t2) & (j == t0) & (k == t1)))
    layers = []
    for layer in range(2):
        top, bottom = layer * n, (layer + 1) * n
        layers.append(np.stack([
            np.stack([top + i, top + j, top + k, bottom + i], axis=1),
            np.stack([top + j, top + k, bottom + i, bottom + j], axis=1),
            np.stack([top + k, bottom + i, bottom + j, bottom + k], axis=1)], axis=1))
    tets = np.concatenate(layers).reshape(-1, 4)
    expected = np.tile(np.repeat(np.where(kept, -1.0, 1.0), 3), 2)
    sign = np.sign(tetrahedra_volumes(points, tets))
    inverted = int(np.sum(sign != expected))
    flip = expected < 0
    tets[flip, 1], tets[flip, 2] = tets[flip, 2].copy(), tets[flip, 1].copy()
    return points, tets, inverted


def tetrahedra_volumes(points, tets) -> np.ndarray:
    """Signed volumes of the tetrahedra (m³); Drake's orientation makes them positive."""
    p = np.asarray(points)[np.asarray(tets)]
    return np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]),
                     p[:, 3] - p[:, 0]) / 6.0


def write_vtk(path, points, tets):
    """A legacy ASCII VTK unstructured grid of tetrahedra (Drake reads it)."""
    lines = ["# vtk DataFile Version 3.0", "drake_polish part", "ASCII",
             "DATASET UNSTRUCTURED_GRID", f"POINTS {len(points)} double"]
    lines += map("%.9g %.9g %.9g".__mod__, map(tuple, np.asarray(points, dtype=float).tolist()))
    lines.append(f"CELLS {len(tets)} {5 * len(tets)}")
    lines += map("4 %d %d %d %d".__mod__, map(tuple, np.asarray(tets).tolist()))
    lines.append(f"CELL_TYPES {len(tets)}")
    lines += ["10"] * len(tets)
    Path(path).write_text("\n".join(lines) + "\n")


def read_vtk(path):
    """(points, tetrahedra) of a legacy ASCII VTK unstructured grid of tetrahedra."""
    tokens = Path(path).read_text().split()
    try:
        i = tokens.index("POINTS")
        n = int(tokens[i + 1])
        points = np.array(tokens[i + 3:i + 3 + 3 * n], dtype=float).reshape(n, 3)
        i = tokens.index("CELLS")
        m = int(tokens[i + 1])
        cells = np.array(tokens[i + 3:i + 3 + 5 * m], dtype=int).reshape(m, 5)
    except (ValueError, IndexError) as error:
        raise ValueError(f"{path}: not a legacy ASCII VTK file of tetrahedra ({error})")
    if not np.all(cells[:, 0] == 4):
        raise ValueError(f"{path}: every cell must be a tetrahedron (4 points)")
    return points, cells[:, 1:]


def read_obj(path):
    """(vertices, triangles) of a Wavefront .obj (polygons fanned into triangles)."""
    lines = Path(path).read_text().splitlines()
    v_lines = [line[2:] for line in lines if line.startswith("v ")]
    f_lines = [line.split()[1:] for line in lines if line.startswith("f ")]
    if not v_lines or not f_lines:
        raise ValueError(f"{path}: no vertices or faces")
    try:
        vertices = np.array([row.split()[:3] for row in v_lines], dtype=float)
    except ValueError as error:
        raise ValueError(f"{path}: a vertex that is not three numbers ({error})") from error
    if all(len(face) == 3 for face in f_lines):  # triangles only: one array at once
        ids = np.array([[int(p.split("/")[0]) for p in face] for face in f_lines])
        ids = np.where(ids > 0, ids - 1, len(vertices) + ids)
        return vertices, ids
    triangles = []
    for face in f_lines:
        ids = [int(p.split("/")[0]) for p in face]
        ids = [i - 1 if i > 0 else len(vertices) + i for i in ids]
        triangles += [(ids[0], ids[k], ids[k + 1]) for k in range(1, len(ids) - 1)]
    return vertices, np.array(triangles)


def top_surface(points, tets, crease_deg: float = 60.0):
    """(vertices, triangles) of the tetrahedral mesh's working surface, re-indexed: the
    boundary faces reached from the most level upward-facing one without crossing a crease
    sharper than `crease_deg` (so that a shell's side walls, square to its surface, stay
    out however steep the surface is at its edge), wound to face up."""
    points = np.asarray(points, dtype=float)
    faces = {}
    for tet in tets:
        for drop in range(4):
            face = tuple(int(tet[k]) for k in range(4) if k != drop)
            faces.setdefault(tuple(sorted(face)), []).append((face, int(tet[drop])))
    boundary, normals = [], []
    for entries in faces.values():
        if len(entries) != 1:
            continue
        (a, b, c), opposite = entries[0]
        normal = np.cross(points[b] - points[a], points[c] - points[a])
        if normal @ (points[opposite] - points[a]) > 0:  # outward, away from its tetrahedron
            normal, (b, c) = -normal, (c, b)
        boundary.append((a, b, c))
        normals.append(normal / np.linalg.norm(normal))
    normals = np.array(normals)
    if not np.any(normals[:, 2] > 0):
        raise ValueError("the tetrahedral mesh has no upward-facing boundary")
    return grown_top(points, boundary, normals, crease_deg)


def grown_top(points, triangles, normals, crease_deg: float = 60.0):
    """(vertices, triangles), re-indexed: the triangles reached from the most level
    upward-facing one across edges whose faces turn by less than `crease_deg`."""
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    top = triangles[grown_mask(triangles, normals, crease_deg)]
    used, inverse = np.unique(top, return_inverse=True)
    return np.asarray(points)[used], inverse.reshape(-1, 3)


def grown_mask(triangles, normals, crease_deg: float = 60.0) -> np.ndarray:
    """Which triangles grown_top keeps."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    normals = np.asarray(normals, dtype=float)
    seed = int(np.argmax(normals[:, 2]))  # the most level face: on the surface, never a wall
    faces, others = edge_neighbours(triangles)
    joined = np.einsum("ij,ij->i", normals[faces], normals[others]) > math.cos(
        math.radians(crease_deg))
    m = len(normals)
    graph = coo_matrix((np.ones(int(joined.sum())), (faces[joined], others[joined])),
                       shape=(m, m))
    _, labels = connected_components(graph, directed=False)
    return labels == labels[seed]


def edge_neighbours(triangles):
    """(f, g): every pair of triangles that share an edge (each pair once, f < g)."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    keys = edge_keys(t)
    face = np.repeat(np.arange(len(t)), 3)
    order = np.argsort(keys, kind="stable")
    keys, face = keys[order], face[order]
    starts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
    counts = np.diff(np.r_[starts, len(keys)])
    pairs = [(face[starts[counts >= 2]], face[starts[counts >= 2] + 1])]
    for start, count in zip(starts[counts > 2], counts[counts > 2]):  # non-manifold edges
        group = face[start:start + count]
        a, b = np.triu_indices(count, 1)
        pairs.append((group[a], group[b]))
    f = np.concatenate([p[0] for p in pairs])
    g = np.concatenate([p[1] for p in pairs])
    keep = f != g
    return np.minimum(f, g)[keep], np.maximum(f, g)[keep]


def read_surface_file(path):
    """(vertices, triangles) of a triangulated surface: .obj by this module, .stl and .ply
    through trimesh (vertices merged). ValueError for a file that holds no surface."""
    if Path(path).suffix.lower() == ".obj":
        return read_obj(path)
    import trimesh  # the STL and PLY readers are trimesh's (a kept library)
    try:
        mesh = trimesh.load(str(path), force="mesh", process=True)
    except Exception as error:  # noqa: BLE001 -- trimesh raises many kinds
        raise ValueError(f"{path}: cannot be read as a mesh ({error})") from error
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError(f"{path}: holds no triangles (a point cloud or an empty file is "
                         f"not a surface)")
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=int)


def is_closed(triangles) -> bool:
    """Whether every edge is shared by exactly two triangles (a solid's boundary)."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if len(t) == 0:
        return False
    _, counts = np.unique(edge_keys(t), return_counts=True)
    return bool(np.all(counts == 2))


def edge_keys(triangles) -> np.ndarray:
    """One integer per directed edge of each triangle ((0,1), (1,2), (2,0) in turn), the
    same for both directions of an edge."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    edges = np.sort(np.stack([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]], axis=1), axis=2)
    return (edges[:, :, 0] * (int(t.max(initial=0)) + 1) + edges[:, :, 1]).ravel()


def working_surface(vertices, triangles, crease_deg: float = 60.0):
    """(vertices, triangles) of a user's part: a solid's (a closed mesh, outward wound) top
    faces grown from the most level one; an open sheet faced up as a whole first.
    ValueError if no face points up."""
    v, t = np.asarray(vertices, dtype=float), np.asarray(triangles, dtype=int)
    if not is_closed(t):
        t = upward(v, t)
    cross = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    area = np.linalg.norm(cross, axis=1)
    t, cross, area = t[area > 0], cross[area > 0], area[area > 0]
    if len(t) == 0:
        raise ValueError("its triangles have no area: not a surface")
    normals = cross / area[:, None]
    if not np.any(normals[:, 2] > 1e-6):
        raise ValueError("no face points up (+z of the part frame): turn it with "
                         "station.part.pose")
    return grown_top(v, t, normals, crease_deg)


def upward(vertices, triangles):
    """The triangles reordered to face +z."""
    v, t = np.asarray(vertices), np.array(triangles)
    nz = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])[:, 2]
    t[nz < 0, 1], t[nz < 0, 2] = t[nz < 0, 2].copy(), t[nz < 0, 1].copy()
    return t


def _boundary_edges(triangles):
    """Edges used by one triangle only, in the triangle's winding (in the order met)."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    directed = np.stack([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]], axis=1).reshape(-1, 2)
    _, first, counts = np.unique(edge_keys(t), return_index=True, return_counts=True)
    once = np.sort(first[counts == 1])
    return [tuple(e) for e in directed[once].tolist()]


def sheet_obj(vertices, triangles, normals, thickness=SHEET_THICKNESS) -> str:
    """The visual sheet: the top surface, its offset `thickness` below and the edge strip."""
    v = np.asarray(vertices, dtype=float)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    n = len(v)
    bottom = v - thickness * np.asarray(normals)
    lines = list(map("v %.6f %.6f %.6f".__mod__, map(tuple, np.vstack([v, bottom]).tolist())))
    edges = np.array(_boundary_edges(t), dtype=np.int64).reshape(-1, 2)
    a, b = edges[:, 0], edges[:, 1]
    strip = np.stack([np.stack([b, a, a + n], axis=1), np.stack([b, a + n, b + n], axis=1)],
                     axis=1).reshape(-1, 3)
    faces = np.concatenate([t, t[:, [0, 2, 1]] + n, strip]) + 1
    lines += map("f %d %d %d".__mod__, map(tuple, faces.tolist()))
    return "\n".join(lines) + "\n"


def sheet_inertia(vertices, triangles, thickness=SHEET_THICKNESS, density=SHEET_DENSITY):
    """(mass, centre of mass, 3x3 inertia about it) of the sheet under the surface, each
    triangle's mass at its centroid half a thickness below."""
    v, t = np.asarray(vertices), np.asarray(triangles)
    cross = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    unit = cross / (2 * area[:, None])
    points = v[t].mean(axis=1) - 0.5 * thickness * unit
    m = density * thickness * area
    mass = float(m.sum())
    com = (m[:, None] * points).sum(axis=0) / mass
    r = points - com
    inertia = np.einsum("i,ij->j", m, r * r).sum() * np.eye(3) - np.einsum("i,ij,ik->jk", m, r, r)
    return mass, com, inertia


def part_sdf(mass, com, inertia, props=CONTACT_PROPERTIES) -> str:
    I = inertia
    return f"""<?xml version="1.0"?>
<!-- Generated by drake_polish.part: a curved shell, body frame at the surface's apex. -->
<sdf version="1.9">
  <model name="plate">
    <link name="plate">
      <inertial>
        <pose>{com[0]:.9g} {com[1]:.9g} {com[2]:.9g} 0 0 0</pose>
        <mass>{mass:.9g}</mass>
        <inertia>
          <ixx>{I[0, 0]:.9g}</ixx><ixy>{I[0, 1]:.9g}</ixy><ixz>{I[0, 2]:.9g}</ixz>
          <iyy>{I[1, 1]:.9g}</iyy><iyz>{I[1, 2]:.9g}</iyz><izz>{I[2, 2]:.9g}</izz>
        </inertia>
      </inertial>
      <visual name="sheet">
        <geometry><mesh><uri>part.obj</uri></mesh></geometry>
        <material><diffuse>0.55 0.72 0.88 0.8</diffuse></material>
      </visual>
      <collision name="sheet">
        <geometry><mesh><uri>part.vtk</uri></mesh></geometry>
        <drake:proximity_properties>
          <drake:compliant_hydroelastic/>
          <drake:hydroelastic_modulus>{props['hydroelastic_modulus']:g}</drake:hydroelastic_modulus>
          <drake:hunt_crossley_dissipation>{props['hunt_crossley_dissipation']:g}</drake:hunt_crossley_dissipation>
          <drake:relaxation_time>{props['relaxation_time']:g}</drake:relaxation_time>
          <drake:mu_static>{props['mu_static']:g}</drake:mu_static>
          <drake:mu_dynamic>{props['mu_dynamic']:g}</drake:mu_dynamic>
        </drake:proximity_properties>
      </collision>
    </link>
  </model>
</sdf>
"""
