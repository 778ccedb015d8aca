"""Working surfaces z = f(x, y) of the parts, in the part frame: analytic and meshed.

`part_surface(config, half_size)` is the part's surface (None for the flat plate); it reads
a user's file (drake_polish.part.user makes its simulated surface) but writes nothing.
"""

import functools
import math
from typing import Optional, Tuple

import numpy as np

from drake_polish.part.config import PartConfig
from drake_polish.part.mesh import SHEET_THICKNESS, vertex_normals
from drake_polish.part.store import cached_surface, surface_key
from drake_polish.part.user import simulated_surface


class Surface:
    """The working surface z = f(x, y) of a part, in the part frame (m), over its footprint.

    Plain-float methods (they run at every plant step): height, normal (unit, outward),
    and `bounds` (x_min, x_max, y_min, y_max) of the footprint.
    """

    bounds: Tuple[float, float, float, float]

    def height(self, x: float, y: float) -> float:
        raise NotImplementedError

    def normal(self, x: float, y: float) -> Tuple[float, float, float]:
        raise NotImplementedError

    def clamp(self, x: float, y: float) -> Tuple[float, float]:
        """(x, y) clamped to the footprint."""
        x0, x1, y0, y1 = self.bounds
        return min(max(x, x0), x1), min(max(y, y0), y1)

    def height_above(self, p, iterations: int = 4):
        """(height, normal): point p's height above the surface along the normal at its
        nearest surface point, and that normal (part frame; fixed-point iteration from the
        point below p; one iteration: along the normal at the point below p)."""
        x, y = self.clamp(p[0], p[1])
        for _ in range(iterations):
            n = self.normal(x, y)
            h = (p[0] - x) * n[0] + (p[1] - y) * n[1] + (p[2] - self.height(x, y)) * n[2]
            x, y = self.clamp(p[0] - h * n[0], p[1] - h * n[1])
        return float(h), n

    @functools.cached_property
    def lowest(self) -> float:
        """The surface's lowest height over its footprint (m; sampled on a 41 x 41 grid)."""
        x0, x1, y0, y1 = self.bounds
        return float(min(self.height(x, y) for x in np.linspace(x0, x1, 41)
                         for y in np.linspace(y0, y1, 41)))

    def project_vertical(self, a, d, iterations: int = 8):
        """The point where the line a + t·d (part frame, d not horizontal) meets the
        surface: fixed-point iteration from the tangent plane at the apex."""
        t = -a[2] / d[2]
        for _ in range(iterations):
            x, y = a[0] + t * d[0], a[1] + t * d[1]
            t = (self.height(*self.clamp(x, y)) - a[2]) / d[2]
        return (a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2])


class AnalyticSurface(Surface):
    """A cylinder, a sphere cap or a saddle with its apex at the origin (PartConfig)."""

    def __init__(self, config: PartConfig, half_size: float):
        self.shape = config.shape
        self.sign = -1.0 if config.convex else 1.0
        self.r = float(config.radius)
        self.r_y = float(config.radius_y if config.radius_y is not None else config.radius)
        self.along_x = config.axis == "x"
        self.bounds = (-half_size, half_size, -half_size, half_size)

    def _gradient(self, x, y):
        """(f, ∂f/∂x, ∂f/∂y)."""
        s, R = self.sign, self.r
        if self.shape == "cylinder":
            w = y if self.along_x else x
            root = math.sqrt(R * R - w * w)
            f, g = s * (R - root), s * w / root
            return (f, 0.0, g) if self.along_x else (f, g, 0.0)
        if self.shape == "sphere":
            root = math.sqrt(R * R - x * x - y * y)
            return s * (R - root), s * x / root, s * y / root
        # Saddle: the quadric with principal radii r (x) and r_y (y) at the apex.
        return (-s * (0.5 * x * x / R - 0.5 * y * y / self.r_y), -s * x / R, s * y / self.r_y)

    def height(self, x, y):
        return self._gradient(x, y)[0]

    def normal(self, x, y):
        _, fx, fy = self._gradient(x, y)
        k = 1.0 / math.sqrt(1.0 + fx * fx + fy * fy)
        return (-fx * k, -fy * k, k)


class MeshSurface(Surface):
    """A triangulated height field (the top of a user's mesh): heights interpolated in each
    triangle, normals from the area-weighted vertex normals (a smooth surface's, not the
    facets')."""

    def __init__(self, vertices, triangles, cell: Optional[float] = None):
        """cell: the lookup's bucket (m); None = 20 mm, or 3 median edges if that is
        finer (a fine file kept as it is)."""
        self.vertices = np.asarray(vertices, dtype=float)
        self.triangles = np.asarray(triangles, dtype=int)
        self.vertex_normals = vertex_normals(self.vertices, self.triangles)
        v = self.vertices
        self.bounds = (float(v[:, 0].min()), float(v[:, 0].max()),
                       float(v[:, 1].min()), float(v[:, 1].max()))
        p = v[self.triangles]
        lo, hi = p[:, :, :2].min(axis=1), p[:, :, :2].max(axis=1)
        if cell is None:
            cell = min(0.02, max(1e-4, 3.0 * float(np.median((hi - lo).max(axis=1)))))
        # Triangles bucketed on an xy grid for the lookup; each triangle's corner a, its edges
        # b - a, c - a and their determinant as plain floats (the lookup runs at every
        # plant step, and numpy's per-element indexing would dominate it).
        self._cell = cell
        self._buckets = _buckets(lo, hi, cell)
        a, b, c = p[:, 0, :2], p[:, 1, :2], p[:, 2, :2]
        u, w = b - a, c - a
        det = u[:, 0] * w[:, 1] - w[:, 0] * u[:, 1]
        self._frames = [tuple(f) for f in np.column_stack(
            [a, u, w, det]).tolist()]
        self._heights = self.vertices[self.triangles, 2].tolist()
        self._last = None  # the triangle the last lookup found the point in
        self.report = None  # a user's file: what became of it (drake_polish.part.user)

    def _weights(self, t, x, y):
        ax, ay, ux, uy, wx, wy, det = self._frames[t]
        w1 = ((x - ax) * wy - wx * (y - ay)) / det
        w2 = (ux * (y - ay) - (x - ax) * uy) / det
        return (1 - w1 - w2, w1, w2)

    def _locate(self, x, y):
        """(triangle, barycentric weights) of the point, or the nearest vertex's triangle."""
        if self._last is not None:
            # The tool moves a fraction of a triangle per plant step: mostly the same one.
            w = self._weights(self._last, x, y)
            if min(w) >= 0:
                return self._last, w
        key = (int(math.floor(x / self._cell)), int(math.floor(y / self._cell)))
        best = None
        for t in self._buckets.get(key, ()):
            if self._frames[t][6] == 0:
                continue
            w = self._weights(t, x, y)
            worst = min(w)
            if best is None or worst > best[2]:
                best = (t, w, worst)
            if worst >= 0:
                self._last = t
                break
        if best is None:  # off the mesh: the nearest vertex, flat around it
            k = int(np.argmin((self.vertices[:, 0] - x) ** 2 + (self.vertices[:, 1] - y) ** 2))
            t = int(np.flatnonzero((self.triangles == k).any(axis=1))[0])
            corner = list(self.triangles[t]).index(k)
            return t, tuple(1.0 if i == corner else 0.0 for i in range(3))
        return best[0], best[1]

    def covers(self, x, y, tolerance: float = 1e-6) -> bool:
        """Whether a face of the mesh lies under (x, y) (an open mesh has holes)."""
        _, w = self._locate(x, y)
        return min(w) >= -tolerance and max(w) <= 1 + tolerance

    def height(self, x, y):
        t, w = self._locate(x, y)
        z = self._heights[t]
        return float(w[0] * z[0] + w[1] * z[1] + w[2] * z[2])

    def normal(self, x, y):
        t, w = self._locate(x, y)
        n = np.asarray(w) @ self.vertex_normals[self.triangles[t]]
        n = n / np.linalg.norm(n)
        return (float(n[0]), float(n[1]), float(n[2]))


def _buckets(lo, hi, cell: float) -> dict:
    """{(i, j): [triangles whose x, y bounding box meets cell (i, j)], in increasing
    order}."""
    i0, i1 = np.floor(lo / cell).astype(np.int64), np.floor(hi / cell).astype(np.int64)
    span = i1 - i0 + 1
    count = span[:, 0] * span[:, 1]
    rank = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    owner = np.repeat(np.arange(len(lo)), count)
    sy = np.repeat(span[:, 1], count)
    ci = np.repeat(i0[:, 0], count) + rank // sy
    cj = np.repeat(i0[:, 1], count) + rank % sy
    order = np.lexsort((owner, cj, ci))
    ci, cj, owner = ci[order], cj[order], owner[order]
    starts = np.flatnonzero(np.r_[True, (ci[1:] != ci[:-1]) | (cj[1:] != cj[:-1])])
    ends = np.r_[starts[1:], len(owner)]
    owners = owner.tolist()
    return {(int(ci[s]), int(cj[s])): owners[s:e] for s, e in zip(starts, ends)}


_SURFACES = {}


def part_surface(config: PartConfig, half_size: float) -> Optional[Surface]:
    """The working surface of the part (None for the flat plate: z = 0, n = +z); a user's
    file's is the simulated one (drake_polish.part.user), its `report` saying what became
    of the file. Reads the file, or the cache's copy of the surface; writes nothing."""
    if not config.curved:
        return None
    key = surface_key(config, half_size)
    if key not in _SURFACES:
        if config.shape != "mesh":
            _SURFACES[key] = AnalyticSurface(config, half_size)
        else:
            found = cached_surface(config, half_size)
            vertices, triangles, report = (found if found is not None
                                           else simulated_surface(config, half_size))
            surface = MeshSurface(vertices, triangles)
            surface.report = report
            _SURFACES[key] = surface
    return _SURFACES[key]


def rest_height(config: PartConfig, half_size: float) -> float:
    """How high the part frame (the apex) sits above the table at rest (m): the sheet's
    lowest point on the table."""
    surface = part_surface(config, half_size)
    return SHEET_THICKNESS if surface is None else SHEET_THICKNESS - surface.lowest
