"""Dwell planning (numpy and scipy): the removal a profile along a path leaves, as a linear
map of the profile, and the bounded, smooth, rate-limited profile whose removal best
matches a target.

A tool centred at x_i, pressing with F, removes by Preston's law (ḣ = k_p·p·|v_t|)

    h(x) = k_p · F · ds · φ(x − x_i)        over a length ds, a pad that only translates
                                            (it slides at its feed: |v_t|·dt = ds)
    h(x) = k_p · F · dt · v̄ · ψ(x − x_i)    over a time dt, a pad that slides by its own
                                            motion (rotary, orbital) at v̄ ≫ the feed

φ is the footprint (the face's pressure per newton, ∫φ dA = 1), ψ the same weighted by the
pad's own speed (∫ψ dA = 1, v̄ its pressure-weighted mean). Over a path sampled at x_i with
lengths w_i and a profile u(s) linear between knots (u = B·c), the map over a grid is

    h = G · B · c,   G[cell, i] = k_p · w_i · (share of the footprint in the cell) / area

with u the force F (N, lever "force"), the dwell per metre τ = 1/v (s/m, lever "feed" at a
fixed F) or their product F·τ (N·s/m, lever "both"). The optics' dwell-time methods (the
removal a convolution of the dwell map with the TIF, inverted by least squares with
Tikhonov regularisation) on a path's profile instead of a map of points: the solve is
scipy.optimize.lsq_linear (bounded least squares, sparse, trust region reflective), the
smoothing a second difference over the knots, the rates limited afterwards (raising the
smoothing, then a slew limit that holds the bounds). The least squares is handed to it on
its square root (the Cholesky factor of the normal matrix, as many rows as knots), on which
its bounded-variable method (BVLS, Stark and Parker 1995) is exact and quick.
"""

import dataclasses
import math
from typing import Optional, Sequence, Tuple

import numpy as np
from scipy import sparse
from scipy.linalg import cholesky, solve_triangular
from scipy.optimize import lsq_linear

LEVERS = ("force", "feed", "both")
# Sub-cell positions a footprint's stamps are computed at, per axis: a path point's place
# within its cell is rounded to the nearest of these (a quarter of a 2 mm cell: 0.5 mm).
STAMP_PHASES = 4
# The orbit's angles an orbital pad's footprint is averaged over.
ORBIT_ANGLES = 24
METHOD = "trf"


@dataclasses.dataclass(frozen=True)
class Footprint:
    """Where a tool's removal lands around its centre, on a grid's cells.

    Attributes:
        cell (m): the grid's cell.
        stamps: [P, P, m, m] shares (each stamp sums to 1): stamps[a, b][j, i] is the share
            in the cell (j − m//2, i − m//2) from the cell holding the centre, for a centre
            at the sub-cell position ((a + ½)/P − ½, (b + ½)/P − ½)·cell in x, y.
        mean_speed (m/s): v̄, the pad's own sliding speed weighted by pressure (1 for a
            pad that only translates: its removal is per metre, not per second).
    """
    cell: float
    stamps: np.ndarray
    mean_speed: float = 1.0

    @property
    def half(self) -> int:
        return self.stamps.shape[-1] // 2


def face_points(side: float, pitch: float, yaw: float = 0.0) -> np.ndarray:
    """Points tiling a square face of `side` (m) at most `pitch` apart, turned by yaw
    about its centre (n² x 2, m)."""
    n = max(2, int(math.ceil(side / pitch)))
    c = (np.arange(n) + 0.5) * side / n - 0.5 * side
    X, Y = np.meshgrid(c, c)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    cy, sy = math.cos(yaw), math.sin(yaw)
    return pts @ np.array([[cy, sy], [-sy, cy]])


def pad_footprint(side: float, cell: float, yaw: float = 0.0, motion: str = "none",
                  rpm: float = 0.0, eccentricity: float = 0.0,
                  pressure=None) -> Footprint:
    """The footprint of a square face of uniform pressure (or `pressure(points)`, any
    shape: it is normalised), for a pad that translates ("none"), spins ("rotary": its
    removal ∝ ω·r) or orbits ("orbital": the face swept round a circle of radius
    `eccentricity` at ω·e)."""
    points = face_points(side, cell / 8.0, yaw)
    weight = np.ones(len(points)) if pressure is None else np.asarray(pressure(points), float)
    weight = weight / weight.sum()
    omega = 2.0 * math.pi * rpm / 60.0
    speed = 1.0
    if motion == "rotary":
        radius = np.hypot(points[:, 0], points[:, 1])
        speed = float(np.sum(weight * omega * radius))
        weight = weight * radius / max(float(np.sum(weight * radius)), 1e-300)
    elif motion == "orbital":
        angles = 2.0 * math.pi * np.arange(ORBIT_ANGLES) / ORBIT_ANGLES
        ring = eccentricity * np.column_stack([np.cos(angles), np.sin(angles)])
        points = (points[None, :, :] + ring[:, None, :]).reshape(-1, 2)
        weight = np.tile(weight, ORBIT_ANGLES) / ORBIT_ANGLES
        speed = omega * eccentricity
    return footprint_of_points(points, weight, cell, speed)


def footprint_of_points(points: np.ndarray, weight: np.ndarray, cell: float,
                        mean_speed: float = 1.0) -> Footprint:
    """A footprint from weighted points about the centre (m; weights summing to 1)."""
    reach = float(np.abs(points).max()) / cell + 1.0
    half = int(math.ceil(reach))
    m = 2 * half + 1
    stamps = np.zeros((STAMP_PHASES, STAMP_PHASES, m, m))
    phases = ((np.arange(STAMP_PHASES) + 0.5) / STAMP_PHASES - 0.5) * cell
    for a, px in enumerate(phases):
        i = np.floor((points[:, 0] + px) / cell + 0.5).astype(int) + half
        for b, py in enumerate(phases):
            j = np.floor((points[:, 1] + py) / cell + 0.5).astype(int) + half
            stamps[a, b] = np.bincount(j * m + i, weight, minlength=m * m).reshape(m, m)
    return Footprint(float(cell), stamps, float(mean_speed))


@dataclasses.dataclass(frozen=True)
class MapGrid:
    """The map's cells: corner (x0, y0) (m), cell side (m), counts, each cell's area on
    the surface (m², [ny, nx])."""
    x0: float
    y0: float
    cell: float
    nx: int
    ny: int
    area: np.ndarray


def resample_path(s: np.ndarray, xy: np.ndarray, step: float):
    """(s_i, xy_i, w_i): points every `step` (at most) of arc length along a polyline with
    arc length s (N, rising) and points xy (N x 2), each with the length it stands for
    (trapezoid weights: Σ w = the length)."""
    length = float(s[-1] - s[0])
    n = max(2, int(math.ceil(length / step)) + 1)
    si = np.linspace(float(s[0]), float(s[-1]), n)
    pts = np.column_stack([np.interp(si, s, xy[:, k]) for k in range(2)])
    w = np.full(n, length / (n - 1))
    w[[0, -1]] *= 0.5
    return si, pts, w


def influence_matrix(footprint: Footprint, grid: MapGrid, points: np.ndarray,
                     weights: np.ndarray, chunk: int = 400) -> sparse.csr_matrix:
    """G [cells, points] (sparse): the depth (m) in each cell (row-major j·nx + i) per
    unit of the lever and of the points' weight (see the module docstring, k_p aside).
    A share past the grid's edge lands in the edge cell (as the removal map's deposit)."""
    cell, h = grid.cell, footprint.half
    m = 2 * h + 1
    offsets = np.arange(m) - h
    OY, OX = np.meshgrid(offsets, offsets, indexing="ij")
    blocks = []
    for start in range(0, len(points), chunk):
        p = points[start:start + chunk]
        u, v = (p[:, 0] - grid.x0) / cell, (p[:, 1] - grid.y0) / cell
        i0, j0 = np.floor(u).astype(int), np.floor(v).astype(int)
        a = np.clip(((u - i0) * STAMP_PHASES).astype(int), 0, STAMP_PHASES - 1)
        b = np.clip(((v - j0) * STAMP_PHASES).astype(int), 0, STAMP_PHASES - 1)
        stamp = footprint.stamps[a, b]  # [k, m, m]
        ii = np.clip(i0[:, None, None] + OX[None], 0, grid.nx - 1)
        jj = np.clip(j0[:, None, None] + OY[None], 0, grid.ny - 1)
        rows = (jj * grid.nx + ii).ravel()
        cols = np.repeat(np.arange(len(p)), m * m)
        area = grid.area.ravel()[rows]
        values = (stamp * weights[start:start + chunk, None, None]).ravel() / area
        keep = values != 0
        blocks.append(sparse.csc_matrix((values[keep], (rows[keep], cols[keep])),
                                        shape=(grid.nx * grid.ny, len(p))))
    return sparse.hstack(blocks).tocsr()


def hat_basis(s: np.ndarray, knots: np.ndarray) -> sparse.csr_matrix:
    """B [len(s), len(knots)]: linear interpolation between knots (rising) at s."""
    k = np.clip(np.searchsorted(knots, s, side="right") - 1, 0, len(knots) - 2)
    w = np.clip((s - knots[k]) / (knots[k + 1] - knots[k]), 0.0, 1.0)
    rows = np.concatenate([np.arange(len(s))] * 2)
    cols = np.concatenate([k, k + 1])
    return sparse.csr_matrix((np.concatenate([1.0 - w, w]), (rows, cols)),
                             shape=(len(s), len(knots)))


def knots_along(length: float, spacing: float) -> np.ndarray:
    """Evenly spaced knots from 0 to `length`, at most `spacing` apart (m)."""
    n = max(2, int(math.ceil(length / spacing)) + 1)
    return np.linspace(0.0, length, n)


@dataclasses.dataclass
class Solution:
    """A solved profile.

    Attributes:
        u: the profile at the knots (the lever's unit).
        piston (m): the uniform layer added to the target (0 unless it was free).
        regularization (-): the smoothing it was solved with (raised to meet the rates).
        rate_limited: whether the slew limit had to change it after the last solve.
        status: scipy's lsq_linear status and message.
    """
    u: np.ndarray
    piston: float
    regularization: float
    rate_limited: bool
    status: str


def second_difference(n: int) -> sparse.csr_matrix:
    """D₂ [n − 2, n]: u[k − 1] − 2u[k] + u[k + 1]."""
    ones = np.ones(n - 2)
    return sparse.diags([ones, -2 * ones, ones], [0, 1, 2], shape=(n - 2, n), format="csr")


def solve_bounded(A: sparse.spmatrix, target: np.ndarray, lo, hi, u0: float,
                  regularization: float, fixed: Optional[dict] = None,
                  free_piston: bool = False) -> Tuple[np.ndarray, float, str]:
    """(u, piston, status): min ‖A·u − (t + c)‖² + λ·‖D₂·u/u₀‖² + λ₀·‖u/u₀ − 1‖² within
    lo ≤ u ≤ hi, by scipy.optimize.lsq_linear.

    A [rows, knots] is the map of the rows (the target region's cells) and t their target
    (m). λ = regularization × the data term's mean column weight (so that the number does
    not depend on the units or the grid), λ₀ = λ/100 (it holds knots that touch no row at
    u₀). fixed: {knot: value} held (the path's ends). free_piston: c, a uniform layer
    (≥ −min t) solved with u (a form is removed up to a constant), else c = 0.
    """
    n = A.shape[1]
    scale_t = float(np.mean(np.abs(target))) or 1.0
    As = sparse.csr_matrix(A) * (u0 / scale_t)
    ts = np.asarray(target, float) / scale_t
    energy = float(As.multiply(As).sum()) / max(1, int((abs(As).sum(axis=0) > 0).sum()))
    lam = regularization * energy
    lam0 = lam / 100.0
    blocks = [As, math.sqrt(lam) * second_difference(n), math.sqrt(lam0) * sparse.eye(n)]
    rhs = [ts, np.zeros(n - 2), math.sqrt(lam0) * np.ones(n)]
    M = sparse.vstack(blocks).tocsc()
    b = np.concatenate(rhs)
    lo = np.broadcast_to(np.asarray(lo, float) / u0, (n,)).copy()
    hi = np.broadcast_to(np.asarray(hi, float) / u0, (n,)).copy()
    x = np.full(n, np.nan)
    fixed = fixed or {}
    for k, value in fixed.items():
        x[k] = value / u0
    held = ~np.isnan(x)
    if held.any():
        b = b - M[:, np.flatnonzero(held)] @ x[held]
    free = np.flatnonzero(~held)
    M = M[:, free]
    lo, hi = lo[free], hi[free]
    if free_piston:
        column = np.zeros(M.shape[0])
        column[:len(ts)] = -1.0
        M = sparse.hstack([M, sparse.csc_matrix(column[:, None])]).tocsc()
        lo = np.append(lo, -float(ts.min()))
        hi = np.append(hi, np.inf)
    # The same least squares on its square root: ‖M·x − b‖² = ‖R·x − z‖² + const with
    # MᵀM = RᵀR (Cholesky) and Rᵀz = Mᵀb, knots × knots instead of cells × knots, where
    # the bounded-variable solver is quick. (lsq_linear wants lo < hi strictly.)
    H = (M.T @ M).toarray()
    R = cholesky(H + 1e-12 * np.trace(H) / len(H) * np.eye(len(H)), lower=False)
    z = solve_triangular(R, M.T @ b, trans="T", lower=False)
    result = lsq_linear(R, z, bounds=(lo, np.maximum(hi, lo + 1e-12)), method=METHOD,
                        tol=1e-10, lsmr_tol="auto", max_iter=500)
    solved = result.x
    piston = float(solved[-1]) * scale_t if free_piston else 0.0
    x[free] = solved[:len(free)]
    return x * u0, piston, f"{result.status}: {result.message}"


def limit_slope(u: np.ndarray, max_step: np.ndarray, lo, hi,
                fixed: Sequence[int] = ()) -> np.ndarray:
    """u with |u[k+1] − u[k]| ≤ max_step[k] (a slew limit, forward then backward), within
    [lo, hi] where u is, the `fixed` knots kept."""
    u = np.array(u, dtype=float)
    keep = set(int(k) for k in fixed)
    for k in range(1, len(u)):
        if k not in keep:
            u[k] = np.clip(u[k], u[k - 1] - max_step[k - 1], u[k - 1] + max_step[k - 1])
    for k in range(len(u) - 2, -1, -1):
        if k not in keep:
            u[k] = np.clip(u[k], u[k + 1] - max_step[k], u[k + 1] + max_step[k])
    return np.clip(u, lo, hi)


def solve_profile(A, target, lo, hi, u0: float, regularization: float, max_step,
                  fixed: Optional[dict] = None, free_piston: bool = False,
                  raises: int = 8) -> Solution:
    """The profile within [lo, hi] whose steps between knots stay within max_step (a
    function of u: the rate limit on this lever), solve_bounded's optimum with the
    smoothing raised (×4 at a time, `raises` times at most) until it does, then the slew
    limit for what is left."""
    reg = regularization
    for attempt in range(raises + 1):
        u, piston, status = solve_bounded(A, target, lo, hi, u0, reg, fixed, free_piston)
        if np.all(np.abs(np.diff(u)) <= max_step(u) * (1 + 1e-9)):
            return Solution(u, piston, reg, False, status)
        if attempt < raises:
            reg *= 4.0
    limited = u
    for _ in range(20):  # the limit may depend on u (a feed's acceleration): iterate
        step = max_step(limited)
        limited = limit_slope(limited, step, lo, hi, tuple((fixed or {}).keys()))
        if np.all(np.abs(np.diff(limited)) <= max_step(limited) * (1 + 1e-9)):
            break
    return Solution(limited, piston, reg, True, status)


def split_both(w: np.ndarray, force0: float, tau0: float, force_bounds, tau_bounds):
    """(F, τ) with F·τ = w as far as the bounds allow: w's change from F₀·τ₀ shared
    equally (in ratio) by the force and the dwell, each clipped to its bounds and the
    other taking what is left."""
    ratio = np.sqrt(np.maximum(w, 1e-300) / (force0 * tau0))
    force = np.clip(force0 * ratio, *force_bounds)
    tau = np.clip(w / force, *tau_bounds)
    force = np.clip(w / tau, *force_bounds)
    return force, tau


def residual_figures(depth: np.ndarray, target: np.ndarray, region: np.ndarray) -> dict:
    """The removal against its target over the region (m in, µm out): the residual's RMS
    and peak to valley after its mean (a uniform layer) is taken off, the mean depth, the
    target's mean and the mean's error (%), and the target's own form (RMS, PV, its mean
    off) that the residual is to be compared with."""
    d, t = depth[region], target[region]
    r = d - t
    r = r - r.mean()
    form = t - t.mean()
    mean_t = float(t.mean())
    return {"residual_rms_um": float(np.sqrt(np.mean(r ** 2))) * 1e6,
            "residual_pv_um": float(r.max() - r.min()) * 1e6,
            "mean_depth_um": float(d.mean()) * 1e6, "target_mean_um": mean_t * 1e6,
            "mean_error_pct": 100.0 * (float(d.mean()) - mean_t) / mean_t if mean_t > 0
            else math.nan,
            "target_form_rms_um": float(np.sqrt(np.mean(form ** 2))) * 1e6,
            "target_form_pv_um": float(form.max() - form.min()) * 1e6}
