"""The part's configuration (station.part): its shape, size, file and the simulated grid."""

import dataclasses
import math
from pathlib import Path
from typing import List, Optional, Union

from drake_polish.errors import ConfigError, require

PART_SHAPES = ("flat", "cylinder", "sphere", "saddle", "mesh")
# The default grid (PartConfig.grid_resolution): facets of at most R/25 (2.3°), within the
# range the part_resolution sweep checked.
FACETS_PER_RADIUS = 25.0
MIN_RESOLUTION, MAX_RESOLUTION = 0.004, 0.024
# A cylinder is straight along its axis: there the grid's spacing bounds no facet angle, and
# fewer cells under the tool make fewer contact polygons (docs/performance.md measured it).
AXIAL_RESOLUTION = 0.1


@dataclasses.dataclass
class PartPoseConfig:
    """Where a user's mesh file's own frame F goes in the part frame P (X_PF).

    Attributes:
        xyz (m): F's origin in P (after the file's scale).
        rpy_deg (deg): F's roll, pitch, yaw in P.
    """
    xyz: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy_deg: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])


MESH_SUFFIXES = (".vtk", ".obj", ".stl", ".ply")
CAD_SUFFIXES = (".step", ".stp")
PART_FILE_SUFFIXES = MESH_SUFFIXES + CAD_SUFFIXES
# The words `resolution` takes besides a number: "auto" (None, the default, says the same)
# and "file" (a mesh file's own triangles).
RESOLUTION_WORDS = ("auto", "file")
DEFAULT_TOLERANCE = 1e-4  # m: 0.1 mm between a user's surface and the simulated one


@dataclasses.dataclass
class PartConfig:
    """The part (station.part).

    Attributes:
        shape: "flat" (the 400x400x3 mm plate of Section 8.2, models/scene/plate.sdf),
            "cylinder", "sphere" (a spherical cap), "saddle" or "mesh" (the user's `file`).
        radius (m): the cylinder's or sphere's radius; the saddle's principal radius along x.
        radius_y (m): the saddle's principal radius along y; None = radius.
        axis: the cylinder's axis in the part frame, "x" or "y".
        convex: True: the surface falls away from the apex (a hood, a roof); False: it rises
            (a trough). The saddle rises along x and falls along y (False swaps them).
        file: shape "mesh": a tetrahedral .vtk (used as it is; its top surface, the faces
            whose outward normal points up, is the working surface), a triangulated
            surface, .obj, .stl or .ply as CAD tools export them (of a closed solid, its top
            faces; of an open sheet, the sheet), or a CAD solid or shell, .step or .stp
            (read by gmsh's OpenCASCADE reader in the file's own length unit; its worked
            faces, `faces`). A surface is resampled (`resolution`) and turned into a shell
            `depth` deep. After `scale` and `pose`, in metres in the part frame (its apex,
            where the tool starts, at the origin), the working surface facing +z, within the
            support's footprint; a relative path is taken from the scenario file's folder. A
            sweep's workers on other machines need the file at the same path.
        scale (m per file unit): the file's units in metres (0.001 for a file in millimetres).
        pose: where the file's frame goes in the part frame (PartPoseConfig).
        faces (face numbers): a .step file's worked faces, by the numbers its reader gives
            them (`python3 -m drake_polish.part.cad FILE` lists them); empty (the default):
            the faces facing the tool, as a mesh's (the most level upward face and those
            joined to it across edges that turn by less than 60°).
        depth (m): the compliant shell's depth along the normal; as the flat plate's box.
        resolution (m or "auto"): the simulated surface's grid spacing. "auto" (or None, the
            default): on a generated shape the smallest radius / 25 within [4, 24] mm (the
            grid's facets then turn by at most 2.3°; the part_resolution sweep: on R 0.3 m,
            12 mm = R/25 matched a 4 mm reference within the seeds' spread and 16 mm
            doubled the worst force error; on R 0.5 m, 8-24 mm all matched); on a surface
            file the coarsest whole millimetre in [4, 24] mm whose grid, fitted to the
            file's working surface, turns by at most 2.3° between adjacent facets and lies
            within `tolerance` of it, or the file's own triangles where they are no more
            than that grid's (or where no grid is within the tolerance). "file": a mesh
            file's own triangles. A number: that grid, refused beyond `tolerance`.
            README, Curved parts; docs/parts.md, A user's file.
        tolerance (m): the largest deviation allowed between a surface file's working
            surface and the simulated one (their largest vertical gap, which bounds their
            Hausdorff distance; part_deviation_mm); a part beyond it is refused when it is
            prepared. Default 1e-4 (0.1 mm).
        axial_resolution (m): a cylinder's grid spacing along its (straight) axis; None =
            AXIAL_RESOLUTION (100 mm), at most the footprint's side. Elsewhere unused.
    The footprint is the plate support's: a square of side 2·station.plate_support.half_size.
    """
    shape: str = "flat"
    radius: float = 0.5
    radius_y: Optional[float] = None
    axis: str = "x"
    convex: bool = True
    file: Optional[str] = None
    scale: float = 1.0
    pose: PartPoseConfig = dataclasses.field(default_factory=PartPoseConfig)
    faces: List[int] = dataclasses.field(default_factory=list)
    depth: float = 0.02
    resolution: Union[float, str, None] = None
    tolerance: float = DEFAULT_TOLERANCE
    axial_resolution: Optional[float] = None

    def smallest_radius(self) -> float:
        """The smallest principal radius of curvature of an analytic shape (m)."""
        if self.shape == "saddle" and self.radius_y is not None:
            return min(self.radius, self.radius_y)
        return self.radius

    def fixed_resolution(self) -> Optional[float]:
        """`resolution` when it is a number (m), else None ("auto", "file" or None)."""
        if self.resolution is None or isinstance(self.resolution, str):
            return None
        return float(self.resolution)

    def grid_resolution(self) -> float:
        """The generated grid's spacing (m): `resolution`, or R_min/25 within [4, 24] mm."""
        if self.fixed_resolution() is not None:
            return self.fixed_resolution()
        return min(MAX_RESOLUTION, max(MIN_RESOLUTION, self.smallest_radius() / FACETS_PER_RADIUS))

    def grid_spacing(self):
        """(along x, along y) of the generated grid (m): grid_resolution across the
        curvature; a cylinder's axial_resolution along its axis."""
        across = self.grid_resolution()
        if self.shape != "cylinder":
            return across, across
        along = AXIAL_RESOLUTION if self.axial_resolution is None else self.axial_resolution
        along = max(along, across)
        return (along, across) if self.axis == "x" else (across, along)

    @property
    def curved(self) -> bool:
        """Whether the part is a generated (or user) shell rather than the flat plate."""
        return self.shape != "flat"

    def validate(self, half_size: float = 0.2):
        require(self.shape in PART_SHAPES, "shape", self.shape,
                f"is not a part shape (choose one of {', '.join(PART_SHAPES)})")
        if not self.curved:
            return self
        require(self.depth > 0, "depth", self.depth, "must be > 0 m")
        self._validate_resolution(half_size)
        if self.axial_resolution is not None:
            require(0 < self.axial_resolution <= 2 * half_size, "axial_resolution",
                    self.axial_resolution,
                    f"must lie in (0, {2 * half_size:g}] m (the footprint's side)")
        if self.shape == "mesh":
            return self._validate_file()
        require(not self.faces, "faces", list(self.faces), "names a .step file's faces: "
                "only shape mesh with a .step or .stp file has them")
        require(self.axis in ("x", "y"), "axis", self.axis, "must be x or y")
        for name in ("radius", "radius_y"):
            value = getattr(self, name)
            if value is not None:
                require(value > 0, name, value, "must be > 0 m")
        # The footprint must lie inside the cylinder or sphere (and keep slopes sane).
        # (A saddle's slope at the edge is reach/radius: the same bound keeps it under 42°.)
        reach = {"cylinder": half_size, "sphere": half_size * math.sqrt(2),
                 "saddle": half_size}[self.shape]
        name = ("radius_y" if self.shape == "saddle" and self.radius_y is not None
                and self.radius_y < self.radius else "radius")
        require(reach < 0.9 * self.smallest_radius(), name, self.smallest_radius(),
                f"m is too small for the {2 * half_size:g} m footprint: a {self.shape} must "
                f"reach {reach:.3f} m from its apex (radius > {reach / 0.9:.3f} m)")
        return self

    def _validate_resolution(self, half_size: float):
        if isinstance(self.resolution, str):
            require(self.resolution in RESOLUTION_WORDS, "resolution", self.resolution,
                    "must be a number (m), auto or file")
            require(self.resolution != "file" or (
                self.shape == "mesh" and self.suffix() in MESH_SUFFIXES), "resolution",
                self.resolution, "keeps a mesh file's own triangles: shape mesh with a .obj, "
                ".stl, .ply or .vtk file (a .step has none: auto or a number)")
        elif self.resolution is not None:
            require(0 < self.resolution <= half_size / 4, "resolution", self.resolution,
                    f"must lie in (0, {half_size / 4:g}] m (a quarter of the half size)")
        require(0 < self.tolerance < math.inf, "tolerance", self.tolerance,
                "must be a finite number > 0 m")

    def suffix(self) -> str:
        """The file's suffix, lower case ("" without a file)."""
        return Path(self.file).suffix.lower() if self.file else ""

    def _validate_file(self):
        if not self.file:
            raise ConfigError("shape mesh needs a file (.vtk, .obj, .stl, .ply, .step or .stp)",
                              key="file")
        require(self.suffix() in PART_FILE_SUFFIXES, "file", self.file,
                "must be a .vtk, .obj, .stl, .ply, .step or .stp")
        require(0 < self.scale < math.inf, "scale", self.scale,
                "must be a finite number > 0 (the file's units in m)")
        for name in ("xyz", "rpy_deg"):
            value = list(getattr(self.pose, name))
            require(len(value) == 3 and all(math.isfinite(v) for v in value),
                    f"pose.{name}", value, "needs three finite numbers")
        faces = list(self.faces)
        if faces:
            require(self.suffix() in CAD_SUFFIXES, "faces", faces,
                    "names a .step file's faces: a mesh file has none (its working surface is "
                    "its faces facing the tool)")
            require(all(isinstance(f, int) and f >= 1 for f in faces)
                    and len(set(faces)) == len(faces), "faces", faces,
                    "must be distinct face numbers >= 1")
        if not Path(self.file).is_file():
            raise ConfigError(f"no such file {self.file!r}", key="file", value=self.file)
        return self
