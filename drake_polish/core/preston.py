"""Preston's law on a grid (numpy): the depth a contact patch removes, deposited on the
cells it covers.

    ḣ = k_p · p · |v_t|      (depth rate along the normal, m/s; k_p in m²/N, p in Pa,
                              v_t the sliding speed against the part, m/s)

A patch is a set of triangles (a hydroelastic contact surface's faces, fanned) with the
pressure at their corners (linear over each). It is sampled at a fixed lattice on the
tool face's plane, half a grid cell apart (patch_samples): each triangle's area is
shared by the lattice points inside it, and each point's volume
k_p·p·|v_t(point)|·(area share)·dt lands on the grid over the point's own square (the
lattice's pitch wide), shared by area among the cells it overlaps: the grid neither
creates nor loses material (a point past the grid's edge lands in the edge cell), and a
pressure or sliding speed that varies over a face (a spinning pad) is resolved within it.
A triangle that holds no lattice point (a sliver) is sampled along its longest edge, a
point per lattice spacing, weighted by its width (sliver_samples). (A lattice per
triangle, fine enough for its longest edge, put tens of thousands of points into the
slivers a box mesh clipped by the face makes; the face's own lattice needs about two
thousand.) patch_update is the whole of one patch's update, the reference of the compiled
core.preston_kernel.
"""

import dataclasses
import math

import numpy as np

# Defined beside the compiled update, so that its disk cache follows their source.
from drake_polish.core.preston_kernel import sliver_bound, sliver_samples

TOOL_MOTIONS = ("none", "rotary", "orbital")


@dataclasses.dataclass(frozen=True)
class FaceLattice:
    """The points a patch is sampled at: n x n, `pitch` apart, centred on the origin of a
    square face of `side` (m), the outermost a quarter to three quarters of a spacing inside
    its edges.

    The pitch is a whole fraction of the removal grid's cell (face_lattice), so that
    every cell a pass crosses holds the same number of the lattice's rows. A lattice that
    tiled the face instead (pitch side/n) aliased against the grid: with 44 rows 0.977
    mm apart over 2 mm cells, one cell in 21 held three rows where the others held two, a
    line of +50 % along every pass (docs/removal.md, "The sampling").
    """
    side: float
    n: int
    pitch: float

    @property
    def first(self) -> float:
        """The first point's coordinate (x and y)."""
        return -0.5 * (self.n - 1) * self.pitch

    @property
    def points(self) -> np.ndarray:
        """All points (n² x 2, m), row by row."""
        c = self.first + np.arange(self.n) * self.pitch
        X, Y = np.meshgrid(c, c)
        return np.column_stack([X.ravel(), Y.ravel()])


def face_lattice(side: float, spacing: float) -> FaceLattice:
    """The lattice `spacing` apart over a square face of `side`: as many points across as
    the face's side holds to the nearest, so that none lies on the face's edges, where the
    patch's edge is (the outermost a quarter to three quarters of a spacing inside)."""
    n = max(1, int(round(side / spacing)))
    return FaceLattice(float(side), n, float(spacing))


def scan_rows(plane_xy: np.ndarray, lattice: FaceLattice, det: np.ndarray = None):
    """patch_samples's scan lines (the same arithmetic, so the same points): per row (its
    triangle [r], its lattice row j [r], the first column i0 [r], the count of points
    [r]), triangle by triangle; plane_xy [t, 3, 2] (m, the face's plane). det: the
    triangles' (corner 1 - corner 0) x (corner 2 - corner 0) on the plane [t], if the
    caller has it."""
    h, n = lattice.pitch, lattice.n
    U = (plane_xy - lattice.first) / h  # lattice units: the points at 0 .. n-1
    # Per triangle and edge (corner c to the next): x and y at c, y at the next, and the
    # edge's run in x and y. Reductions over the three corners are written column by
    # column: numpy's reduction along a short axis costs tens of ns per row.
    X, Y = U[..., 0], U[..., 1]
    edges = np.empty((len(U), 5, 3))
    edges[:, 0], edges[:, 1] = X, Y
    edges[:, 2] = Y[:, (1, 2, 0)]
    np.subtract(X[:, (1, 2, 0)], X, out=edges[:, 3])
    np.subtract(edges[:, 2], Y, out=edges[:, 4])
    extent = np.empty((2, len(U)))
    np.minimum(np.minimum(Y[:, 0], Y[:, 1], out=extent[0]), Y[:, 2], out=extent[0])
    np.maximum(np.maximum(Y[:, 0], Y[:, 1], out=extent[1]), Y[:, 2], out=extent[1])
    j0, j1 = np.minimum(np.maximum(np.ceil(extent), 0), n).astype(int)
    # A triangle seen edge on (or degenerate) holds no point: its rounding could put one
    # on its line.
    if det is None:
        e1, e2 = plane_xy[:, 1] - plane_xy[:, 0], plane_xy[:, 2] - plane_xy[:, 0]
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    rows = np.where(np.abs(det) > 1e-6 * h * h, np.maximum(j1 - j0, 0), 0)
    tri = np.repeat(np.arange(len(U)), rows)
    j = np.repeat(j0 - (np.cumsum(rows) - rows), rows) + np.arange(len(tri))
    # Each row's span in x: where it crosses the triangle's edges (half open in y).
    P0, P1, Q1, D0, D1 = np.take(edges, tri, axis=0).transpose(1, 0, 2)
    y = j[:, None].astype(float)
    # Half open in y: P1 <= y < Q1 or Q1 <= y < P1, i.e. one end at or below y.
    crosses = (P1 <= y) != (Q1 <= y)
    x = P0 + (y - P1) * D0 / np.where(crosses, D1, 1.0)
    low, high = np.where(crosses, x, np.inf), np.where(crosses, x, -np.inf)
    ends = np.empty((2, len(tri)))
    np.minimum(np.minimum(low[:, 0], low[:, 1], out=ends[0]), low[:, 2], out=ends[0])
    np.maximum(np.maximum(high[:, 0], high[:, 1], out=ends[1]), high[:, 2], out=ends[1])
    ends = np.minimum(np.maximum(np.ceil(ends), 0), n)
    i0, i1 = np.where(np.isfinite(ends), ends, 0).astype(int)
    return tri, j, i0, np.maximum(i1 - i0, 0)


def patch_samples(triangles: np.ndarray, plane_xy: np.ndarray, lattice: FaceLattice,
                  area: np.ndarray = None):
    """Where a patch is sampled: (triangle of each sample [m], barycentric weights [m, 3],
    area share [m]).

    triangles [t, 3, 3] (any frame) and plane_xy [t, 3, 2] (the same corners on the face's
    plane, where the lattice lies). Each triangle takes the lattice points inside it, found
    row by row (scan lines, half open in x and y, so that a point on an edge two triangles
    share goes to one of them); the sampled triangles' area is shared equally by their
    points (a symmetric patch deposits symmetrically), and a triangle that holds none (a
    sliver, or a strip of the face's side seen edge on) is sampled along its longest edge
    (sliver_samples; at its centroid if that edge is no longer than the lattice's pitch)
    with all of its area: the shares sum to the patch's area exactly. area: the
    triangles' areas [t] if the caller has them (m²)."""
    count = len(triangles)
    if count == 0:
        return np.zeros(0, dtype=int), np.zeros((0, 3)), np.zeros(0)
    if area is None:
        area = 0.5 * np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0],
                                             triangles[:, 2] - triangles[:, 0]), axis=1)
    h = lattice.pitch
    tri, j, i0, span = scan_rows(plane_xy, lattice)
    owner = np.repeat(tri, span)
    i = np.repeat(i0, span) + np.arange(len(owner)) - np.repeat(np.cumsum(span) - span, span)
    j = np.repeat(j, span)
    # Barycentric weights of the points in their triangles (on the plane).
    px, py = lattice.first + i * h, lattice.first + j * h
    a = plane_xy[owner, 0]
    e1, e2 = plane_xy[owner, 1] - a, plane_xy[owner, 2] - a
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    dx, dy = px - a[:, 0], py - a[:, 1]
    b1 = (dx * e2[:, 1] - dy * e2[:, 0]) / det
    b2 = (e1[:, 0] * dy - e1[:, 1] * dx) / det
    held = np.bincount(owner, minlength=count)
    empty_owner, empty_bary, empty_fraction = empty_samples(
        triangles, plane_xy, np.flatnonzero(held == 0), lattice)
    owners = np.concatenate([owner, empty_owner])
    weights = np.concatenate([np.column_stack([1.0 - b1 - b2, b1, b2]),
                              np.where(np.isnan(empty_bary), 1.0 / 3.0, empty_bary)])
    sampled = float(area[held > 0].sum())
    shares = np.concatenate([np.full(len(owner), sampled / max(len(owner), 1)),
                             area[empty_owner] * empty_fraction])
    return owners, weights, shares


def empty_samples(triangles, plane_xy, empty, lattice):
    """sliver_samples of the triangles `empty` (core.preston_kernel): (each sample's triangle
    [e], its barycentric weights [e, 3], NaN for a centroid, its share of its triangle's
    area [e]). A Python loop over the slivers: the numpy path's (the compiled update runs
    the same function compiled)."""
    owners, barys, fractions = [], [], []
    most = sliver_bound(lattice.n)
    bary, fraction = np.empty((most, 3)), np.empty(most)
    for t in empty:
        k = sliver_samples(triangles[t], plane_xy[t], lattice.pitch, bary, fraction)
        owners.append(np.full(k, t))
        barys.append(bary[:k].copy() if k > 1 else np.full((1, 3), np.nan))
        fractions.append(fraction[:k].copy() if k > 1 else np.ones(1))
    if not owners:
        return np.zeros(0, dtype=int), np.zeros((0, 3)), np.zeros(0)
    return np.concatenate(owners), np.concatenate(barys), np.concatenate(fractions)


class PatchSampler:
    """patch_samples's samples of a patch, with values given at the triangles' corners
    interpolated at them, in a few numpy calls on arrays that are reused from one patch to
    the next (a patch is a few dozen triangles and two thousand points: what costs is each
    numpy call's overhead and each fresh large array's first touch, not the arithmetic).

    The points, triangles and area shares are patch_samples's (the same scan, scan_rows);
    the barycentric interpolation is written per triangle as an affine function of the
    point, q(x, y) = q0 + qx·x + qy·y (its coefficients from the corners), so that a sample
    costs one gather of its triangle's coefficients; it equals patch_samples's weights
    applied to the corners up to rounding. A triangle that holds no point is sampled at its
    centroid, after the points, as there.
    """

    def __init__(self, lattice: FaceLattice):
        self.lattice = lattice
        n = lattice.n
        c = lattice.first + np.arange(n) * lattice.pitch  # as patch_samples's first + i·h
        # Point k = j·n + i, and one more at the origin for the centroids' samples.
        self._px = np.append(np.tile(c, n), 0.0)
        self._py = np.append(np.repeat(c, n), 0.0)
        self._arange = np.arange(n * n)
        self._buffer = np.empty(0)

    def sample(self, plane_xy: np.ndarray, values: np.ndarray, area: np.ndarray,
               share_row: int, corners: np.ndarray) -> np.ndarray:
        """The values at the samples [c, m] (a view of a buffer the next call reuses).

        plane_xy [t, 3, 2]: the corners on the face's plane (m); values [t, 3, c]: c
        quantities at the corners; area [t] (m²); row `share_row` of the result comes
        multiplied by each sample's area share (patch_samples's shares); corners [t, 3, 3]:
        the triangles (for the slivers' samples, sliver_samples)."""
        count, quantities = values.shape[0], values.shape[2]
        n = self.lattice.n
        a = plane_xy[:, 0]
        e1, e2 = plane_xy[:, 1] - a, plane_xy[:, 2] - a
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        tri, j, i0, span = scan_rows(plane_xy, self.lattice, det)
        ends = np.cumsum(span)
        m = int(ends[-1]) if len(ends) else 0
        held = np.bincount(tri, span, minlength=count)
        empty, bary, fraction = empty_samples(corners, plane_xy, np.flatnonzero(held == 0),
                                              self.lattice)
        arange = self._arange[:m] if m <= len(self._arange) else np.arange(m)
        owner = np.concatenate((np.repeat(tri, span), count + np.arange(len(empty))))
        point = np.concatenate((np.repeat(j * n + i0 - (ends - span), span) + arange,
                                np.full(len(empty), n * n)))
        table = _affine_coefficients(a, e1, e2, det, values, empty, bary)
        share = float(area[held > 0].sum()) / max(m, 1)
        table[:count, :, share_row] *= share
        table[count:, 0, share_row] *= area[empty] * fraction
        size = len(owner)
        if self._buffer.size < 3 * quantities * size:
            self._buffer = np.empty(3 * quantities * size + 4096)
        F = self._buffer[:3 * quantities * size].reshape(3 * quantities, size)
        np.take(table.reshape(len(table), -1).T, owner, axis=1, out=F, mode="clip")
        q, qx, qy = F[:quantities], F[quantities:2 * quantities], F[2 * quantities:]
        qx *= self._px.take(point)
        qy *= self._py.take(point)
        q += qx
        q += qy
        return q


def _affine_coefficients(a, e1, e2, det, values, empty, bary) -> np.ndarray:
    """[t + e, 3, c]: each triangle's (q0, qx, qy) of q(x, y) = q0 + qx·x + qy·y through
    its corners' values (a: corner 0, e1, e2: the edges from it, on the plane), then the
    value at each sample of an empty one (q0 alone): at the barycentric weights bary [e,
    3], or its centroid's where they are NaN (empty_samples)."""
    count = len(values)
    # The barycentric (b1, b2) of a point d from corner 0 are K·d, K = adj([e1 e2]) / det;
    # q = q_corner0 + b1·(q1 - q0) + b2·(q2 - q0).
    K = np.empty((count, 2, 2))
    K[:, 0, 0], K[:, 0, 1], K[:, 1, 0], K[:, 1, 1] = e2[:, 1], -e1[:, 1], -e2[:, 0], e1[:, 0]
    K /= np.where(det != 0, det, 1.0)[:, None, None]  # a degenerate one holds no point
    table = np.zeros((count + len(empty), 3, values.shape[2]))
    gradient = table[:count, 1:]
    np.matmul(K, values[:, 1:] - values[:, :1], out=gradient)
    table[:count, 0] = values[:, 0] - (a[:, None] @ gradient)[:, 0]
    table[count:, 0] = values[empty].sum(axis=1) / 3.0
    along = ~np.isnan(bary[:, 0])
    if along.any():
        table[count:, 0][along] = np.einsum("ec,ecq->eq", bary[along], values[empty[along]])
    return table


def patch_update(local: np.ndarray, pressure: np.ndarray, affine: np.ndarray, kdt: float,
                 sampler: PatchSampler, spread: float, volume: np.ndarray):
    """One patch sampled and deposited (RemovalAccumulator's update): (the volume deposited
    (m³), the pressure field's normal force (N), Σ p·A·|v_t| over the triangles at their
    centroids (N·m/s: times k_p, the volume rate a uniformly sliding patch deposits)).

    local [t, 3, 3]: the triangles' corners in the TCP frame (the face's plane is its x,
    y); pressure [t, 3] at the corners (Pa); affine [4, 5]: a point r's cell and velocity
    against the part as [r, 1] times it; kdt: k_p·dt (m²·s/N); spread: the lattice's pitch
    in cells; volume [ny, nx] (m³), added to in place. core.preston_kernel.patch_update is
    the same, compiled; this is its reference and its fallback."""
    if len(local) == 0:  # as the compiled update: nothing deposited
        return 0.0, 0.0, 0.0
    # Each triangle's normal (its sign does not matter: only the normal component of the
    # velocity is removed) and area.
    cross = _cross_rows(local[:, 1] - local[:, 0], local[:, 2] - local[:, 0])
    double_area = _row_norms(cross)
    normals = cross / np.where(double_area > 0, double_area, 1.0)[:, None]
    area = 0.5 * double_area
    # What a sample needs, at the corners, interpolated at the samples together: its cell
    # (part frame), k_p·p·dt (times its area share) and its sliding velocity. The velocity
    # is affine in the point and its tangential part linear in it, so the corners'
    # interpolate is the sample's own.
    count = len(local)
    values = np.empty((count, 3, 6))
    mapped = local.reshape(-1, 3) @ affine[:3]
    mapped += affine[3]
    values[..., :5] = mapped.reshape(count, 3, 5)
    values[..., 5] = kdt * pressure
    sliding = values[..., 2:5]
    sliding -= np.einsum("tcj,tj->tc", sliding, normals)[..., None] * normals[:, None]
    sampled = sampler.sample(local[..., :2], values, area, share_row=5, corners=local)
    amounts = np.sqrt(np.einsum("ij,ij->j", sampled[2:5], sampled[2:5]))
    amounts *= sampled[5]
    # Each sample over its lattice square, shared by area among the cells it overlaps.
    deposit_cells(volume, sampled[:2], amounts, spread)
    # The triangles' own sum, evaluated at their centroids (the pressure is linear over
    # each): what the deposit must conserve for a patch whose sliding speed is uniform.
    p_c = pressure.sum(axis=1) / 3.0
    speed_c = _row_norms(sliding.sum(axis=1) / 3.0)
    return (float(amounts.sum()), float(np.dot(p_c, area)),
            float(np.dot(p_c * area, speed_c)))


def _cross_rows(a, b) -> np.ndarray:
    """Row-wise a x b of [n, 3] arrays (np.cross's generality costs more here)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _row_norms(a) -> np.ndarray:
    """The rows' Euclidean norms (as np.linalg.norm(a, axis=1) computes them)."""
    return np.sqrt((a * a).sum(axis=1))


def pad_velocity(kind: str, rpm: float, eccentricity: float, t: float, r_T: np.ndarray):
    """The pad's own velocity in the tool frame (m/s) at points r_T (..., 3, tool frame,
    from the tool axis at the face), kinematically: "rotary" spins about the tool's z at
    rpm; "orbital" moves the whole pad on a circle of radius `eccentricity` at rpm."""
    if kind == "none" or rpm == 0:
        return np.zeros_like(r_T)
    w = 2.0 * math.pi * rpm / 60.0
    if kind == "rotary":
        return np.stack([-w * r_T[..., 1], w * r_T[..., 0], np.zeros(r_T.shape[:-1])], axis=-1)
    v = w * eccentricity * np.array([-math.sin(w * t), math.cos(w * t), 0.0])
    return np.broadcast_to(v, r_T.shape).copy()


def deposit(volume: np.ndarray, x0: float, y0: float, cell: float, xy: np.ndarray,
            amounts: np.ndarray, spread: float = 0.0):
    """Adds each amount to the cells of `volume` [ny, nx] around its point (x, y) (cells of
    side `cell` from the corner x0, y0; points past the edge land in the edge cells): with
    `spread` (m), over the square of that side centred on the point, shared by area among
    the cells it overlaps; without, all in the cell the point lies in."""
    uv = np.empty((2, len(xy)))
    uv[0], uv[1] = (xy[:, 0] - x0) / cell, (xy[:, 1] - y0) / cell
    deposit_cells(volume, uv, amounts, spread / cell)


def deposit_cells(volume: np.ndarray, uv: np.ndarray, amounts: np.ndarray,
                  spread: float = 0.0):
    """deposit's, the points given in cells from the corner: uv [2, m] = ((x - x0),
    (y - y0)) / cell, and `spread` in cells (at most 1: a square overlaps at most two cells
    along each axis).

    Why a point's square: a lattice point stands for the square around it; put all in one
    cell, a lattice whose rows fall on the cells unevenly (a row on a cell's edge, or a
    spacing that does not divide the cell) makes lines along a pass. Shared by area, the
    rows' squares cover the pass continuously wherever it runs."""
    if not uv.shape[1]:
        return
    if spread > 0:
        low = uv - 0.5 * spread
        first = np.floor(low)
        share = np.minimum(first + 1.0 - low, spread) / spread  # in the first cell, per axis
        i = first.astype(np.intp)
        uv = np.concatenate([i, i + [[1], [0]], i + [[0], [1]], i + 1], axis=1)
        sx, sy = share
        amounts = np.concatenate([amounts * sx * sy, amounts * (1 - sx) * sy,
                                  amounts * sx * (1 - sy), amounts * (1 - sx) * (1 - sy)])
    ny, nx = volume.shape
    # Truncation is the floor wherever it matters: a point before the first cell clips
    # to it either way.
    ij = uv.astype(np.intp)
    np.minimum(ij, ((nx - 1,), (ny - 1,)), out=ij)
    np.maximum(ij, 0, out=ij)
    if not volume.flags.c_contiguous:  # reshape would copy: add in place instead
        np.add.at(volume, (ij[1], ij[0]), amounts)
        return
    # Summed per cell over the span of cells the points cover (a patch covers a few hundred
    # of the map's cells): np.add.at's element-wise adds cost twice as much.
    index = ij[1] * nx + ij[0]
    lo, hi = int(index.min()), int(index.max()) + 1
    volume.reshape(-1)[lo:hi] += np.bincount(index - lo, amounts, minlength=hi - lo)


def uniformity(depth: np.ndarray, region: np.ndarray) -> dict:
    """The removal's figures over a region (depth in m): mean, peak to valley, RMS of the
    non-uniformity (std/mean), and the share with at least half the mean depth."""
    values = depth[region]
    if values.size == 0:
        return {"mean_depth_um": math.nan, "pv_um": math.nan, "uniformity_rms_pct": math.nan,
                "coverage_pct": math.nan}
    mean = float(values.mean())
    return {"mean_depth_um": mean * 1e6, "pv_um": float(values.max() - values.min()) * 1e6,
            "uniformity_rms_pct": 100.0 * float(values.std()) / mean if mean > 0 else math.nan,
            "coverage_pct": 100.0 * float(np.mean(values >= 0.5 * mean)) if mean > 0 else 0.0}
