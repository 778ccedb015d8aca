"""CAD parts: a STEP file's worked faces, read by gmsh's OpenCASCADE reader and tessellated
finely (the resampling, drake_polish.part.resample, then puts them on the grid the contact
needs).

Units: STEP files declare their length unit (millimetres for most CAD tools). OpenCASCADE
converts what it reads to metres here, and the points are handed on in the file's declared
unit, so `station.part.scale` means for a .step what it means for a mesh: the file's unit
in metres (0.001 for millimetres).

OpenCASCADE's unit is process-wide: code that uses gmsh after this module (to write a STEP
file, say) sets Geometry.OCCTargetUnit itself.

Faces: numbered as gmsh's OpenCASCADE import numbers them (from 1, in the file's order);
`python3 -m drake_polish.part.cad FILE` lists them with their kind, area, centre and the
outward normal at their centre. A solid's faces are oriented outward (OpenCASCADE's
orientation); a shell's (no solid) are turned to face up, as an open mesh's.

The tessellation: at most TESSELLATION_SIZE (5 mm) and 720 elements per turn of curvature
(0.5° per element), but no finer than 0.5 mm; its own chord error is measured (each
triangle's centre against its face, gmsh's closest point) and reported beside the grid's
deviation.
"""

import dataclasses
import math
import re
import sys
import threading
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np

TESSELLATION_SIZE = 0.005       # m in the part frame: the largest triangle's side
TESSELLATION_MIN_SIZE = 0.0005  # m: the smallest (a small fillet is not refined further)
ELEMENTS_PER_TURN = 720         # gmsh's Mesh.MeshSizeFromCurvature: 0.5° per element
_SI_PREFIX = {"": 1.0, "MILLI": 1e-3, "CENTI": 1e-2, "DECI": 0.1, "MICRO": 1e-6,
              "KILO": 1e3}
_NAMED_UNITS = {"INCH": 0.0254, "FOOT": 0.3048, "MILLIMETRE": 1e-3, "METRE": 1.0}
_LOCK = threading.Lock()  # gmsh holds one model per process


def step_length_unit(path) -> float:
    """The STEP file's declared length unit in metres (its first LENGTH_UNIT; millimetres,
    OpenCASCADE's own default, if it declares none)."""
    text = Path(path).read_text(encoding="latin-1", errors="replace")
    for statement in text.split(";"):
        if "LENGTH_UNIT" not in statement:
            continue
        si = re.search(r"SI_UNIT\s*\(\s*(\$|\.(\w+)\.)\s*,\s*\.METRE\.", statement)
        if si:
            return _SI_PREFIX.get(si.group(2) or "", 1e-3)
        named = re.search(r"CONVERSION_BASED_UNIT\s*\(\s*'([^']*)'", statement)
        if named and named.group(1).upper() in _NAMED_UNITS:
            return _NAMED_UNITS[named.group(1).upper()]
    return 1e-3


@dataclasses.dataclass
class StepFace:
    """One face of a STEP file: its number, kind (gmsh's: Plane, Cylinder, BSpline
    surface, ...), area (file units²), centre and outward normal at its centre (file
    frame)."""
    number: int
    kind: str
    area: float
    centre: List[float]
    normal: List[float]


class _Gmsh:
    """gmsh with the file imported (OpenCASCADE, in metres), quiet; one at a time."""

    def __init__(self, path):
        self.path = str(path)

    def __enter__(self):
        try:
            import gmsh  # the CAD kernel (a kept library: gmsh's OpenCASCADE reader)
        except (ImportError, OSError) as error:  # its wheel needs a few system libraries
            raise ValueError(
                f"{self.path}: STEP files are read by gmsh, which did not load ({error}); on "
                f"Debian or Ubuntu: apt install libglu1-mesa libxcursor1 libxft2 "
                f"libxinerama1") from error
        _LOCK.acquire()
        self.gmsh = gmsh
        try:
            gmsh.initialize(readConfigFiles=False, interruptible=False)
            # gmsh keeps its options across finalize and initialize: start from its own.
            gmsh.option.restoreDefaults()
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setString("Geometry.OCCTargetUnit", "M")
            gmsh.model.occ.importShapes(self.path)
            gmsh.model.occ.synchronize()
        except Exception as error:  # noqa: BLE001 -- gmsh raises plain Exceptions
            self.__exit__(None, None, None)
            raise ValueError(f"{self.path}: cannot be read as STEP ({error})") from error
        return gmsh

    def __exit__(self, *exc):
        try:
            if self.gmsh.isInitialized():
                self.gmsh.option.restoreDefaults()  # leave none of ours to a later user
                self.gmsh.finalize()
        finally:
            _LOCK.release()
        return False


def _faces(gmsh, unit: float) -> List[StepFace]:
    faces = []
    for _, tag in gmsh.model.getEntities(2):
        lo, hi = gmsh.model.getParametrizationBounds(2, tag)
        normal = gmsh.model.getNormal(tag, [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2])
        faces.append(StepFace(int(tag), gmsh.model.getType(2, tag),
                              gmsh.model.occ.getMass(2, tag) / unit ** 2,
                              [c / unit for c in gmsh.model.occ.getCenterOfMass(2, tag)],
                              [float(n) for n in normal[:3]]))
    return faces


def step_faces(path) -> List[StepFace]:
    """The faces of a STEP file, numbered as `read_step` numbers them."""
    unit = step_length_unit(path)
    with _Gmsh(path) as gmsh:
        return _faces(gmsh, unit)


@dataclasses.dataclass
class StepSurface:
    """A STEP file's faces tessellated: vertices (file units), triangles (outward if
    `solid`), the face number of each triangle, and the tessellation's chord error
    (file units, the largest distance of a triangle's centre from its face)."""
    vertices: np.ndarray
    triangles: np.ndarray
    face_of: np.ndarray
    solid: bool
    faces: List[StepFace]
    chord_error: float


def read_step(path, numbers: Sequence[int], size: float, keep=None,
              largest_area: float = math.inf) -> StepSurface:
    """The faces `numbers` (all if empty) of a STEP file tessellated at most `size` apart
    (file units); `keep(face)`, if given, picks among all faces instead. ValueError naming
    the face numbers the file has, for a number it has not, or when the faces' area is
    above `largest_area` (file units²: a file at the wrong scale, whose tessellation would
    take hours)."""
    unit = step_length_unit(path)
    with _Gmsh(path) as gmsh:
        faces = _faces(gmsh, unit)
        have = [f.number for f in faces]
        missing = [n for n in numbers if n not in have]
        if missing:
            raise ValueError(f"has no face {', '.join(map(str, missing))} (its faces are "
                             f"{_ranges(have)}; python3 -m drake_polish.part.cad FILE lists "
                             f"them)")
        wanted = list(numbers) or [f.number for f in faces if keep is None or keep(f)]
        area = sum(f.area for f in faces if f.number in wanted)
        if area > largest_area:
            raise ValueError(f"its worked faces' area, {area:.4g} in its own unit², is "
                             f"larger than the support's footprint at that scale")
        solid = bool(gmsh.model.getEntities(3))
        _mesh(gmsh, [n for n in have if n not in wanted], size * unit)
        vertices, triangles, face_of, error = _tessellation(gmsh, wanted)
    if len(triangles) == 0:
        raise ValueError("its faces gave no triangles")
    return StepSurface(vertices / unit, triangles, face_of, solid, faces, error / unit)


def _mesh(gmsh, unwanted, size_m: float):
    """Tessellates the faces left after removing `unwanted` (the volumes go too)."""
    gmsh.model.removeEntities(gmsh.model.getEntities(3))
    if unwanted:
        gmsh.model.removeEntities([(2, n) for n in unwanted])
    for name, value in (("Mesh.MeshSizeFromCurvature", ELEMENTS_PER_TURN),
                        ("Mesh.MeshSizeMax", size_m),
                        ("Mesh.MeshSizeMin", size_m * TESSELLATION_MIN_SIZE / TESSELLATION_SIZE),
                        ("Mesh.MeshSizeFromPoints", 0),
                        ("Mesh.MeshSizeExtendFromBoundary", 0)):
        gmsh.option.setNumber(name, value)
    gmsh.model.mesh.generate(2)


def _tessellation(gmsh, wanted):
    tags, coords, _ = gmsh.model.mesh.getNodes()
    lookup = np.full(int(tags.max()) + 1 if len(tags) else 1, -1, dtype=np.int64)
    lookup[tags.astype(np.int64)] = np.arange(len(tags))
    points = coords.reshape(-1, 3)
    triangles, owners, error = [], [], 0.0
    for number in wanted:
        types, _, nodes = gmsh.model.mesh.getElements(2, number)
        for kind, ids in zip(types, nodes):
            if kind != 2:  # 3-node triangles only (gmsh's element type 2)
                continue
            tri = lookup[np.asarray(ids, dtype=np.int64)].reshape(-1, 3)
            triangles.append(tri)
            owners.append(np.full(len(tri), number))
            centres = points[tri].mean(axis=1)
            closest, _ = gmsh.model.getClosestPoint(2, number, centres.ravel().tolist())
            gap = np.linalg.norm(np.asarray(closest).reshape(-1, 3) - centres, axis=1)
            error = max(error, float(gap.max(initial=0.0)))
    if not triangles:
        return points[:0], np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=int), 0.0
    triangles = np.concatenate(triangles)
    used, inverse = np.unique(triangles, return_inverse=True)
    return points[used], inverse.reshape(-1, 3), np.concatenate(owners), error


def _ranges(numbers) -> str:
    numbers = sorted(numbers)
    if numbers and numbers == list(range(numbers[0], numbers[-1] + 1)):
        return f"{numbers[0]}-{numbers[-1]}" if len(numbers) > 1 else str(numbers[0])
    return ", ".join(map(str, numbers))


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Lists a STEP file's faces: python3 -m drake_polish.part.cad FILE."""
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1:
        print("usage: python3 -m drake_polish.part.cad FILE.step", file=sys.stderr)
        return 2
    try:
        unit, faces = step_length_unit(args[0]), step_faces(args[0])
    except (OSError, ValueError) as error:
        print(f"drake_polish.part.cad: {error}", file=sys.stderr)
        return 2
    print(f"{args[0]}: {len(faces)} faces; length unit {unit:g} m (station.part.scale)")
    print(f"{'face':>4}  {'kind':<16} {'area (unit²)':>14}  {'centre (file frame)':<32} "
          f"outward normal at the centre")
    for f in faces:
        centre = "(" + ", ".join(f"{c:.6g}" for c in f.centre) + ")"
        normal = ", ".join(f"{n:+.3f}" for n in f.normal)
        print(f"{f.number:>4}  {f.kind:<16} {f.area:>14.6g}  {centre:<32} ({normal})")
    return 0


__all__ = ["ELEMENTS_PER_TURN", "StepFace", "StepSurface", "TESSELLATION_SIZE", "read_step",
           "step_faces", "step_length_unit"]


if __name__ == "__main__":
    sys.exit(main())
