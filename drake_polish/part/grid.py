"""The structured grid of a resampled surface (Grid), and what is measured: the smallest
radius of curvature of the surface it is fitted to, the turn between the grid's facets, and
its deviation from that surface.

The deviation is the largest vertical gap between the two surfaces, found exactly: both are
piecewise linear over x, y, so the gap's extremes lie at the vertices of their overlay
(either mesh's vertices and the crossings of the field's edges with the grid's lines and
diagonals). It bounds their Hausdorff distance from above: every point of either surface
has one of the other that far, straight above or below it (and on slopes up to θ the
Hausdorff distance is at least cos θ of it).
"""

import dataclasses
import math
from typing import Tuple

import numpy as np

from drake_polish.part.locate import heights_at, ranks
from drake_polish.part.mesh import _with_band, edge_keys

# The curvature is measured at the coarsest grid's scale: a quadratic fitted over ±12 mm
# (a 24 mm window) on a 2 mm lattice, so that a file's own facets (up to about a window)
# average out; a feature finer than that is the tolerance's to catch.
CURVATURE_SCALE, CURVATURE_STEP = 0.012, 0.002


@dataclasses.dataclass
class Grid:
    """A structured grid over x, y: lines `xs`, `ys`, heights `z` (len(ys) x len(xs)), the
    cells `kept` (those wholly over the surface it was fitted to). Cell (j, i) holds the
    triangles (a, b, d) and (a, d, c), a = (xs[i], ys[j]), d = (xs[i+1], ys[j+1])."""
    xs: np.ndarray
    ys: np.ndarray
    z: np.ndarray
    kept: np.ndarray

    def mesh(self) -> Tuple[np.ndarray, np.ndarray]:
        """(vertices, triangles) of the kept cells, counter-clockwise seen from +z."""
        nx = len(self.xs)
        j, i = np.nonzero(self.kept)
        a = j * nx + i
        b, c, d = a + 1, a + nx, a + nx + 1
        triangles = np.stack([np.stack([a, b, d], 1), np.stack([a, d, c], 1)], 1).reshape(-1, 3)
        used, inverse = np.unique(triangles, return_inverse=True)
        X, Y = np.meshgrid(self.xs, self.ys)
        vertices = np.column_stack([X.ravel(), Y.ravel(), self.z.ravel()])[used]
        return vertices, inverse.reshape(-1, 3)

    def cell_of(self, points):
        """(i, j, u, v): each point's cell and its coordinates in it (u, v in [0, 1])."""
        p = np.asarray(points, dtype=float)
        i = np.clip(np.searchsorted(self.xs, p[:, 0], "right") - 1, 0, len(self.xs) - 2)
        j = np.clip(np.searchsorted(self.ys, p[:, 1], "right") - 1, 0, len(self.ys) - 2)
        u = (p[:, 0] - self.xs[i]) / (self.xs[i + 1] - self.xs[i])
        v = (p[:, 1] - self.ys[j]) / (self.ys[j + 1] - self.ys[j])
        return i, j, u, v

    def weights(self, i, j, u, v):
        """(nodes (k x 3, flat indices), weights (k x 3)) of points in their cells."""
        nx = len(self.xs)
        a = j * nx + i
        lower = v <= u
        nodes = np.where(lower[:, None], np.stack([a, a + 1, a + nx + 1], 1),
                         np.stack([a, a + nx + 1, a + nx], 1))
        w = np.where(lower[:, None], np.stack([1 - u, u - v, v], 1),
                     np.stack([1 - v, u, v - u], 1))
        return nodes, w

    def height(self, points) -> np.ndarray:
        """z of the grid's surface at each point's x, y (NaN off its kept cells)."""
        p = np.asarray(points, dtype=float)
        i, j, u, v = self.cell_of(p)
        nodes, w = self.weights(i, j, u, v)
        slack = 1e-9
        on = (u >= -slack) & (u <= 1 + slack) & (v >= -slack) & (v <= 1 + slack) & self.kept[j, i]
        z = np.einsum("ij,ij->i", w, self.z.ravel()[nodes])
        return np.where(on, z, np.nan)


def grid_lines(bounds, spacing: float, edge_band: float):
    """(xs, ys): lines at most `spacing` apart over the bounds, and a line `edge_band` inside
    each edge (grid_surface's)."""
    x0, x1, y0, y1 = bounds
    nx = max(2, int(math.ceil((x1 - x0) / spacing - 1e-9))) + 1
    ny = max(2, int(math.ceil((y1 - y0) / spacing - 1e-9))) + 1
    return (_with_band(np.linspace(x0, x1, nx), edge_band),
            _with_band(np.linspace(y0, y1, ny), edge_band))


def smallest_radius(vertices, triangles, scale: float = CURVATURE_SCALE,
                    step: float = CURVATURE_STEP) -> float:
    """The smallest principal radius of curvature of a height field (m; inf if flat), at
    the scale of the coarsest grid: at each point of a lattice `step` apart, the shape
    operator of the quadratic z = f(x, y) fitted by least squares to the field's heights
    within ±`scale` in x and y (a point whose window leaves the field is skipped). A
    quadratic fit over a window is a separable filter on a square lattice (its x², y² and
    xy terms are orthogonal there), so the whole field costs a few correlations."""
    from scipy.ndimage import correlate1d
    v = np.asarray(vertices, dtype=float)
    x0, x1, y0, y1 = v[:, 0].min(), v[:, 0].max(), v[:, 1].min(), v[:, 1].max()
    step = max(step, max(x1 - x0, y1 - y0) / 1000)  # a field far larger than a part
    m = max(1, int(round(scale / step)))
    if (x1 - x0) < 2 * m * step or (y1 - y0) < 2 * m * step:
        m = max(1, int(min(x1 - x0, y1 - y0) / (2 * step)))
    xs = np.arange(x0, x1 + 0.5 * step, step)
    ys = np.arange(y0, y1 + 0.5 * step, step)
    X, Y = np.meshgrid(np.clip(xs, x0, x1), np.clip(ys, y0, y1))
    z = heights_at(v, triangles, np.column_stack([X.ravel(), Y.ravel()])).reshape(X.shape)
    valid = ~np.isnan(z)
    z = np.where(valid, z, 0.0)
    o = np.arange(-m, m + 1) * step
    n = len(o)
    even = (o ** 2 - np.mean(o ** 2)) / np.sum((o ** 2 - np.mean(o ** 2)) ** 2)
    odd, mean = o / np.sum(o ** 2), np.full(n, 1.0 / n)

    def filtered(wx, wy):
        return correlate1d(correlate1d(z, wx, axis=1, mode="constant"), wy, axis=0,
                           mode="constant")
    fxx, fyy = 2 * filtered(even, mean), 2 * filtered(mean, even)
    fxy, fx, fy = filtered(odd, odd), filtered(odd, mean), filtered(mean, odd)
    whole = correlate1d(correlate1d(valid.astype(float), np.ones(n), axis=1, mode="constant"),
                        np.ones(n), axis=0, mode="constant") > n * n - 0.5
    kappa = _largest_curvature(fx, fy, fxx, fxy, fyy)[whole]
    return math.inf if kappa.size == 0 or kappa.max() <= 0 else float(1.0 / kappa.max())


def _largest_curvature(fx, fy, fxx, fxy, fyy):
    """The larger |principal curvature| of z = f(x, y) from its derivatives (the shape
    operator's eigenvalues)."""
    w = np.sqrt(1 + fx ** 2 + fy ** 2)
    E, F, G = 1 + fx ** 2, fx * fy, 1 + fy ** 2
    L, M, N = fxx / w, fxy / w, fyy / w
    det = E * G - F ** 2
    mean = (E * N - 2 * F * M + G * L) / (2 * det)
    gauss = (L * N - M ** 2) / det
    return np.abs(mean) + np.sqrt(np.maximum(mean ** 2 - gauss, 0.0))


def facet_turn_deg(grid: Grid) -> float:
    """The largest angle between the normals of neighbouring facets of the kept cells
    (degrees): across each cell's diagonal and across the edges between cells."""
    X, Y = np.meshgrid(grid.xs, grid.ys)
    P = np.stack([X, Y, grid.z], axis=-1)
    a, b, c, d = P[:-1, :-1], P[:-1, 1:], P[1:, :-1], P[1:, 1:]
    lower = _unit(np.cross(b - a, d - a))  # (a, b, d)
    upper = _unit(np.cross(d - a, c - a))  # (a, d, c)
    kept = grid.kept
    pairs = [(lower, upper, kept),
             (lower[1:], upper[:-1], kept[1:] & kept[:-1]),          # across y = const
             (lower[:, :-1], upper[:, 1:], kept[:, :-1] & kept[:, 1:])]  # across x = const
    worst = 0.0
    for n1, n2, both in pairs:
        if both.any():
            cos = np.clip(np.einsum("...k,...k->...", n1, n2)[both], -1.0, 1.0)
            worst = max(worst, float(np.degrees(np.arccos(cos.min()))))
    return worst


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def deviation(vertices, triangles, grid: Grid) -> float:
    """The largest vertical gap between the height field and the grid's surface (m), at
    every vertex of their overlay; a vertex of the field off the grid's kept cells counts
    with its distance to the nearest grid node (an upper bound)."""
    v = np.asarray(vertices, dtype=float)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    gv, _ = grid.mesh()
    gaps = [np.abs(heights_at(v, t, gv[:, :2]) - gv[:, 2])]
    points, z_field = _overlay_points(v, t, grid)
    z_grid = grid.height(points)
    on = ~np.isnan(z_grid)
    gaps.append(np.abs(z_field[on] - z_grid[on]))
    off = ~on[:len(v)]
    if off.any():
        from scipy.spatial import cKDTree
        gaps.append(cKDTree(gv).query(v[off])[0])
    gaps = np.concatenate(gaps)
    return float(np.nanmax(gaps)) if gaps.size else 0.0


def _overlay_points(v, t, grid: Grid):
    """(x, y points, the field's z there): the field's vertices, then where its edges
    cross the grid's lines x = xs[i], y = ys[j] and its cells' diagonals."""
    keys = np.unique(edge_keys(t))
    n = int(t.max(initial=0)) + 1
    edges = np.stack([keys // n, keys % n], axis=1)
    p, q = v[edges[:, 0]], v[edges[:, 1]]
    params = [np.zeros(len(edges)), np.ones(len(edges))]
    owners = [np.arange(len(edges))] * 2
    for axis, lines in ((0, grid.xs), (1, grid.ys)):
        lo, hi = np.minimum(p[:, axis], q[:, axis]), np.maximum(p[:, axis], q[:, axis])
        first = np.searchsorted(lines, lo, "right")
        count = np.maximum(np.searchsorted(lines, hi, "left") - first, 0)
        edge = np.repeat(np.arange(len(edges)), count)
        line = lines[np.repeat(first, count) + ranks(count)]
        params.append((line - p[edge, axis]) / (q[edge, axis] - p[edge, axis]))
        owners.append(edge)
    s, edge = np.concatenate(params), np.concatenate(owners)
    order = np.lexsort((s, edge))
    s, edge = s[order], edge[order]
    # Pieces between consecutive crossings lie in one cell each: where u - v changes sign
    # along a piece, the piece crosses the cell's diagonal.
    same = edge[1:] == edge[:-1]
    e, s0, s1 = edge[:-1][same], s[:-1][same], s[1:][same]
    mid = p[e] + 0.5 * (s0 + s1)[:, None] * (q[e] - p[e])
    i, j, _, _ = grid.cell_of(mid[:, :2])

    def diagonal_offset(sv):
        point = p[e] + sv[:, None] * (q[e] - p[e])
        return ((point[:, 0] - grid.xs[i]) / (grid.xs[i + 1] - grid.xs[i])
                - (point[:, 1] - grid.ys[j]) / (grid.ys[j + 1] - grid.ys[j]))
    f0, f1 = diagonal_offset(s0), diagonal_offset(s1)
    cross = (f0 * f1 < 0)
    s_diag = s0[cross] + (s1[cross] - s0[cross]) * f0[cross] / (f0[cross] - f1[cross])
    s = np.r_[s, s_diag]
    edge = np.r_[edge, e[cross]]
    points = p[edge] + s[:, None] * (q[edge] - p[edge])
    points = np.vstack([v, points])
    return points[:, :2], points[:, 2]


__all__ = ["Grid", "deviation", "facet_turn_deg", "grid_lines", "smallest_radius"]
