"""A user's surface resampled onto the grid its shape needs.

A file's triangles are what its CAD tool chose; the contact's pace is set by the triangles
under the tool (docs/performance.md) and the physics by the shape. `resampled` fits a
structured grid, the generated parts' own (an edge band half the shell's depth inside each
edge, two triangles per cell), to the file's working surface: its heights are first the
least-squares fit of the file's heights at a lattice of samples in every cell, then
reweighted toward the smallest largest gap (Lawson's iteration, the best of a few kept), so
that the grid's facets lie on both sides of a curved surface rather than all below it as
an interpolation's do (on the shipped wavy panel at 20 mm: 0.148 mm interpolated, 0.100 mm
least squares, 0.077 mm reweighted).

`choose_grid` picks the coarsest grid (the fewest cells along the longer side) of spacing
within [4, 24] mm that keeps the generated shapes' rule, spacing <= the smallest radius of
curvature / 25 (the file's, grid.smallest_radius: at the coarsest grid's scale), and lies
within the tolerance of the file (grid.deviation, exact).
"""

import dataclasses
import math
from typing import Optional

import numpy as np

from drake_polish.part.config import FACETS_PER_RADIUS, MAX_RESOLUTION, MIN_RESOLUTION
from drake_polish.part.grid import (Grid, deviation, facet_turn_deg, grid_lines,
                                    smallest_radius)
from drake_polish.part.locate import heights_at

LAWSON_ITERATIONS = 8


def _refined(lines, k: int) -> np.ndarray:
    """The lines with k - 1 more between each pair."""
    steps = np.linspace(0.0, 1.0, k + 1)[:-1]
    inner = (lines[:-1, None] + np.diff(lines)[:, None] * steps[None, :]).ravel()
    return np.r_[inner, lines[-1]]


def _subdivisions(spacing: float) -> int:
    """Samples per cell side: about every 2.5 mm, 4 to 8 of them."""
    return int(min(8, max(4, round(spacing / 0.0025))))


def _blocks_all(mask, k: int) -> np.ndarray:
    """For each cell of a lattice refined k times, whether all its (k+1) x (k+1) lattice
    points are set."""
    ny, nx = (mask.shape[0] - 1) // k, (mask.shape[1] - 1) // k
    rows = mask[:, :-1].reshape(mask.shape[0], nx, k).all(axis=2) & mask[:, k::k]
    return rows[:-1].reshape(ny, k, nx).all(axis=1) & rows[k::k]


def fit_grid(vertices, triangles, xs, ys, k: int):
    """(least-squares grid, reweighted grid) over lines xs, ys fitted to the height field
    at a lattice of k x k samples per cell (each weighted by its cell's area); a cell is
    kept when every sample of it (its corners and edges too) lies over the surface."""
    fx, fy = _refined(xs, k), _refined(ys, k)
    FX, FY = np.meshgrid(fx, fy)
    zs = heights_at(vertices, triangles, np.column_stack([FX.ravel(), FY.ravel()])
                    ).reshape(FY.shape)
    covered = ~np.isnan(zs)
    kept = _blocks_all(covered, k)
    grids = [Grid(xs, ys, np.full((len(ys), len(xs)), np.nan), kept) for _ in range(2)]
    if not kept.any():
        return grids
    # Each sample in the cell below-left of it (those on the last lines in the last cell).
    ci = np.minimum(np.arange(len(fx)) // k, len(xs) - 2)
    cj = np.minimum(np.arange(len(fy)) // k, len(ys) - 2)
    CI, CJ = np.meshgrid(ci, cj)
    take = kept[CJ, CI] & covered
    i, j = CI[take], CJ[take]
    u = (FX[take] - xs[i]) / (xs[i + 1] - xs[i])
    v = (FY[take] - ys[j]) / (ys[j + 1] - ys[j])
    nodes, w = grids[0].weights(i, j, u, v)
    unknown, column = np.unique(nodes, return_inverse=True)
    area = (xs[i + 1] - xs[i]) * (ys[j + 1] - ys[j])
    solutions = _lawson(w, column.reshape(-1, 3), len(unknown), zs[take], area)
    turns = []
    for _, z in solutions:
        grids[1].z.ravel()[unknown] = z
        turns.append(facet_turn_deg(grids[1]))
    # The reweighted fits that turn their facets by no more than the least squares' (plus
    # 0.1°: minimax fits can kink at the edges): of those, the smallest largest residual.
    allowed = [k for k, turn in enumerate(turns) if turn <= turns[0] + 0.1]
    best = min(allowed, key=lambda k: solutions[k][0])
    grids[0].z.ravel()[unknown] = solutions[0][1]
    grids[1].z.ravel()[unknown] = solutions[best][1]
    return grids


def _lawson(w, column, n, b, area):
    """[(largest residual, node heights)] of the least-squares fit and of each step of
    Lawson's iteration (each sample's weight times its residual)."""
    from scipy.sparse import coo_matrix, diags
    from scipy.sparse.linalg import spsolve
    rows = np.repeat(np.arange(len(b)), 3)
    A = coo_matrix((w.ravel(), (rows, column.ravel())), shape=(len(b), n)).tocsr()
    weight = area / area.mean()
    solutions = []
    for _ in range(LAWSON_ITERATIONS + 1):
        W = diags(weight)
        normal = (A.T @ W @ A).tocsc()
        # A light pull toward the mean height keeps the system regular (1e-9 of the normal
        # matrix's diagonal: it moves no node measurably).
        mu = 1e-9 * float(normal.diagonal().mean())
        z = spsolve(normal + diags(np.full(n, mu)), A.T @ (weight * b) + mu * b.mean())
        residual = np.abs(A @ z - b)
        solutions.append((float(residual.max()), z))
        weight = weight * np.maximum(residual, 1e-12 * max(1.0, float(residual.max())))
        weight = weight / weight.mean()
    return solutions


@dataclasses.dataclass
class Resampled:
    """A resampled surface: the grid and its mesh, the grid's spacing (m; the larger of
    its two), the smallest radius of curvature seen on it (m), its facets' largest turn
    (deg) and its deviation from the file (m)."""
    grid: Grid
    vertices: np.ndarray
    triangles: np.ndarray
    spacing: float
    smallest_radius: float
    facet_turn_deg: float
    deviation: float

    def keeps_the_rule(self) -> bool:
        """Whether the spacing is within the generated shapes' rule: at most R/25 (and at
        most the finest grid, 4 mm, whatever the radius)."""
        return self.spacing <= max(MIN_RESOLUTION, self.smallest_radius / FACETS_PER_RADIUS
                                   ) * (1 + 1e-9)


def resampled(vertices, triangles, cells: int, edge_band: float,
              radius: Optional[float] = None) -> Resampled:
    """The height field fitted on a grid of `cells` cells along the longer side of its
    x, y bounds (the shorter side as many as keep the spacing), plus the edge band; radius:
    the field's smallest radius of curvature (m), measured here if not given."""
    v = np.asarray(vertices, dtype=float)
    radius = smallest_radius(v, triangles) if radius is None else radius
    bounds = (v[:, 0].min(), v[:, 0].max(), v[:, 1].min(), v[:, 1].max())
    spacing = max(bounds[1] - bounds[0], bounds[3] - bounds[2]) / cells
    xs, ys = grid_lines(bounds, spacing, edge_band)
    _, grid = fit_grid(v, triangles, xs, ys, _subdivisions(spacing))
    if not grid.kept.any():
        raise ValueError(f"no cell of a {spacing * 1e3:.3g} mm grid lies wholly over its "
                         f"working surface (a surface with holes or a narrow outline keeps "
                         f"its own triangles with station.part.resolution: file)")
    gv, gt = grid.mesh()
    return Resampled(grid, gv, gt, float(spacing), radius, facet_turn_deg(grid),
                     deviation(v, triangles, grid))


def resampled_at(vertices, triangles, spacing: float, edge_band: float) -> Resampled:
    """The height field fitted on a grid at most `spacing` (m) apart."""
    v = np.asarray(vertices, dtype=float)
    side = max(np.ptp(v[:, 0]), np.ptp(v[:, 1]))
    return resampled(v, triangles, max(1, int(math.ceil(side / spacing - 1e-9))), edge_band)


def choose_grid(vertices, triangles, tolerance: float, edge_band: float,
                most_triangles: Optional[int] = None):
    """(the coarsest grid of spacing in [4, 24] mm that keeps the rule and the tolerance,
    or None; the finest grid tried). None also when every grid that could pass has at
    least `most_triangles` triangles (the file's own are then no more). Each failed try
    predicts the next from how the rule (∝ spacing) and the deviation (∝ spacing²) scale;
    between a failure and a pass, bisection."""
    v = np.asarray(vertices, dtype=float)
    side = max(np.ptp(v[:, 0]), np.ptp(v[:, 1]))
    fewest = max(1, int(math.ceil(side / MAX_RESOLUTION - 1e-9)))
    most = max(fewest, int(math.ceil(side / MIN_RESOLUTION - 1e-9)))
    radius = smallest_radius(v, triangles)
    passed, failed, tried = None, fewest - 1, {}
    cells = fewest
    while True:
        result = tried[cells] = resampled(v, triangles, cells, edge_band, radius)
        ok = (result.keeps_the_rule() or cells == most) and result.deviation <= tolerance
        if ok:
            passed = cells
        else:
            failed = cells
        too_many = most_triangles is not None and len(result.triangles) >= most_triangles
        if passed is not None and passed - failed <= 1:
            break
        if passed is None and (cells == most or too_many):
            break
        if passed is None:
            grow = max(result.spacing / max(MIN_RESOLUTION,
                                            result.smallest_radius / FACETS_PER_RADIUS),
                       math.sqrt(result.deviation / tolerance), 1.0)
            cells = min(most, max(failed + 1, int(math.ceil(cells * grow))))
        else:
            cells = (passed + failed + 1) // 2
    best = tried[passed] if passed is not None else None
    if best is not None and most_triangles is not None and len(best.triangles) >= most_triangles:
        best = None
    return best, tried[max(tried)]


__all__ = ["LAWSON_ITERATIONS", "Resampled", "choose_grid", "fit_grid", "resampled",
           "resampled_at"]
