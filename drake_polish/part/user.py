"""A user's part file made the simulated surface: read (a mesh, or a STEP file's faces),
placed (`scale`, `pose`), its working surface found and checked against the footprint, then
resampled onto the grid its shape needs (`resolution`, drake_polish.part.resample).
PartReport says what became of it; nothing here writes.
"""

import dataclasses
import math
from typing import List, Optional

import numpy as np

from drake_polish.errors import ConfigError
from drake_polish.part.config import CAD_SUFFIXES, PartConfig
from drake_polish.part.mesh import (grown_mask, read_surface_file, read_vtk, top_surface,
                                    upward, working_surface)
from drake_polish.part.resample import Resampled, choose_grid, resampled_at


@dataclasses.dataclass
class PartReport:
    """What became of a user's part file: the simulated surface against the file's.

    Attributes:
        source (-): "resampled" (a grid fitted to the file's working surface), "file" (the
            file's own triangles) or "volume" (a .vtk's tetrahedra, used as they are).
        file_triangles (-): the triangles of the file's working surface (a .step's: of its
            tessellation).
        triangles (-): the simulated surface's triangles.
        spacing (m): the grid's spacing (None: not resampled).
        deviation (m): the largest vertical gap between the file's working surface and the
            simulated one, an upper bound on their Hausdorff distance (0: the file's own
            triangles); of a .step, plus its tessellation's chord error.
        smallest_radius (m): the smallest radius of curvature seen on the grid (None: not
            resampled; inf: flat).
        facet_turn_deg (deg): the largest turn between the grid's neighbouring facets.
        faces (face numbers): a .step's worked faces.
        chord_error (m): a .step's tessellation's own chord error (in `deviation`).
        why (-): how the simulated surface was chosen, in words.
    """
    source: str
    file_triangles: int
    triangles: int
    spacing: Optional[float] = None
    deviation: float = 0.0
    smallest_radius: Optional[float] = None
    facet_turn_deg: Optional[float] = None
    faces: List[int] = dataclasses.field(default_factory=list)
    chord_error: float = 0.0
    why: str = ""

    def line(self) -> str:
        """One line for a log: what the tool works on and how far it is from the file."""
        faces = f"faces {', '.join(map(str, self.faces))}; " if self.faces else ""
        if self.source != "resampled":
            return f"{faces}the file's own {self.triangles} triangles ({self.why})"
        return (f"{faces}resampled on a {self.spacing * 1e3:.1f} mm grid, {self.triangles} "
                f"triangles from the file's {self.file_triangles}, within "
                f"{self.deviation * 1e3:.3f} mm of it ({self.why})")


def rotation(config: PartConfig) -> np.ndarray:
    """R_PF of the file's pose: Drake's RollPitchYaw, R = Rz(yaw)·Ry(pitch)·Rx(roll)."""
    roll, pitch, yaw = np.radians(np.asarray(config.pose.rpy_deg, dtype=float))
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                              math.sin(pitch), math.cos(yaw), math.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def file_to_part(config: PartConfig, points) -> np.ndarray:
    """A user's file's points in the part frame: scaled, then placed by the pose."""
    return (config.scale * np.asarray(points, dtype=float)) @ rotation(config).T + np.asarray(
        config.pose.xyz, dtype=float)


def user_tetrahedra(config: PartConfig):
    """(points in the part frame, tetrahedra) of a user's .vtk."""
    points, tets = read_vtk(config.file)
    return file_to_part(config, points), tets


def _step_working_surface(config: PartConfig, half_size: float):
    """(vertices in the part frame, triangles, worked face numbers, chord error (m)) of a
    .step: the named faces, or those facing the tool grown as a mesh's."""
    from drake_polish.part.cad import TESSELLATION_SIZE, read_step
    R = rotation(config)
    # Four footprints' worth of area at the given scale, at most (else refused before
    # tessellating: a millimetre file left at scale 1 would take hours).
    step = read_step(config.file, list(config.faces), TESSELLATION_SIZE / config.scale,
                     keep=lambda face: (R @ np.asarray(face.normal))[2] > 0,
                     largest_area=4 * (2 * half_size) ** 2 / config.scale ** 2)
    v, t = file_to_part(config, step.vertices), step.triangles
    cross = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    area = np.linalg.norm(cross, axis=1)
    good = area > 0
    t, cross, area, face_of = t[good], cross[good], area[good], step.face_of[good]
    if config.faces:
        for number in config.faces:
            if step.solid and cross[face_of == number].sum(axis=0)[2] <= 0:
                raise ValueError(f"face {number} faces away from the tool (its outward normal "
                                 f"points down the part frame's z after station.part.pose)")
        t = t if step.solid else upward(v, t)
        used, inverse = np.unique(t, return_inverse=True)
        vertices, triangles, worked = v[used], inverse.reshape(-1, 3), list(config.faces)
    else:
        if not step.solid:
            t = upward(v, t)
            cross = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
        normals = cross / area[:, None]
        if not np.any(normals[:, 2] > 1e-6):
            raise ValueError("no face points up (+z of the part frame): turn it with "
                             "station.part.pose, or name the faces (station.part.faces)")
        kept = grown_mask(t, normals)
        worked = sorted({int(f) for f in face_of[kept]})
        used, inverse = np.unique(t[kept], return_inverse=True)
        vertices, triangles = v[used], inverse.reshape(-1, 3)
    return vertices, triangles, worked, step.chord_error * config.scale


def user_working_surface(config: PartConfig, half_size: float):
    """(vertices, triangles, worked faces, chord error (m)) of the file's working surface in
    the part frame; ValueError if it is larger than (or off) the support's footprint."""
    faces, chord = [], 0.0
    if config.suffix() == ".vtk":
        vertices, triangles = top_surface(*user_tetrahedra(config))
    elif config.suffix() in CAD_SUFFIXES:
        try:
            vertices, triangles, faces, chord = _step_working_surface(config, half_size)
        except ValueError as error:
            if "footprint" not in str(error):
                raise
            from drake_polish.part.cad import step_length_unit
            raise ValueError(f"{error} (set station.part.scale to the file's units; the file "
                             f"declares its unit {step_length_unit(config.file):g} m)") from error
    else:
        vertices, triangles = read_surface_file(config.file)
        vertices, triangles = working_surface(file_to_part(config, vertices), triangles)
    lo, hi = vertices[:, :2].min(axis=0), vertices[:, :2].max(axis=0)
    if np.any(lo < -half_size - 1e-3) or np.any(hi > half_size + 1e-3):
        unit = ""
        if config.suffix() in CAD_SUFFIXES:
            from drake_polish.part.cad import step_length_unit
            unit = f"; the file declares its unit {step_length_unit(config.file):g} m"
        raise ValueError(
            f"its working surface spans x {lo[0]:.3f} to {hi[0]:.3f} m, y {lo[1]:.3f} to "
            f"{hi[1]:.3f} m in the part frame: larger than (or off) the support's footprint "
            f"of ±{half_size:g} m (set station.part.scale to the file's units, e.g. 0.001 for "
            f"millimetres{unit}, and station.part.pose to place it)")
    return vertices, triangles, faces, chord


def simulated_surface(config: PartConfig, half_size: float):
    """(vertices, triangles, PartReport) of the surface the tool works on: the file's
    working surface, or a grid fitted to it (`resolution`)."""
    vertices, triangles, faces, chord = user_working_surface(config, half_size)
    n = len(triangles)
    if config.suffix() == ".vtk":
        return vertices, triangles, PartReport("volume", n, n, faces=faces,
                                               why="a .vtk is used as it is")
    if config.resolution == "file":
        return vertices, triangles, PartReport("file", n, n, why="resolution: file")
    band = 0.5 * config.depth
    step = config.suffix() in CAD_SUFFIXES
    if config.fixed_resolution() is not None:
        grid = resampled_at(vertices, triangles, config.fixed_resolution(), band)
        return _resampled(grid, n, faces, chord, f"resolution {config.fixed_resolution():g} m")
    best, finest = choose_grid(vertices, triangles, config.tolerance, band,
                               None if step else n)
    if best is not None:
        return _resampled(best, n, faces, chord, "resolution auto: the coarsest grid within "
                          "R/25 and the tolerance")
    if step:
        return _resampled(finest, n, faces, chord, "resolution auto: no grid of 4-24 mm is "
                          "within the tolerance; the finest tried")
    return vertices, triangles, PartReport(
        "file", n, n, why="resolution auto: no grid within R/25 and the tolerance has fewer "
        "triangles")


def check_tolerance(config: PartConfig, report: PartReport):
    """ConfigError (key `tolerance`) if the simulated surface lies beyond the tolerance of
    the file's."""
    if report is not None and report.deviation > config.tolerance:
        raise ConfigError(
            f"{config.tolerance!r} m ({config.tolerance * 1e3:g} mm) is less than the "
            f"{report.deviation * 1e3:.3f} mm between {config.file} and its simulated surface "
            f"({report.line()}): raise station.part.tolerance or set a finer "
            f"station.part.resolution",
            key="tolerance", value=config.tolerance)


def _resampled(grid: Resampled, n, faces, chord, why):
    return grid.vertices, grid.triangles, PartReport(
        "resampled", n, len(grid.triangles), grid.spacing, grid.deviation + chord,
        grid.smallest_radius, grid.facet_turn_deg, faces, chord, why)


__all__ = ["PartReport", "check_tolerance", "file_to_part", "rotation", "simulated_surface",
           "user_tetrahedra", "user_working_surface"]
