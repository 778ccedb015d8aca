"""Preston's law on a grid (numpy only): the depth a contact patch removes, deposited on the
cells it covers.

    ḣ = k_p · p · |v_t|      (depth rate along the normal, m/s; k_p in m²/N, p in Pa,
                              v_t the sliding speed against the part, m/s)

A patch is a set of triangles (a hydroelastic contact surface's faces, fanned) with the
pressure at their corners (linear over each). It is sampled at a fixed lattice on the
tool face's plane, at most half a grid cell apart (patch_samples): each triangle's area is
shared by the lattice points inside it, and each point's volume
k_p·p·|v_t(point)|·(area share)·dt lands in the grid cell it falls in: the grid neither
creates nor loses material (a point past the grid's edge lands in the edge cell), and a
pressure or sliding speed that varies over a face (a spinning pad) is resolved within it.
(A lattice per triangle, fine enough for its longest edge, put tens of thousands of points
into the slivers a box mesh clipped by the face makes; the face's own lattice needs about
two thousand.)
"""

import math

import numpy as np

TOOL_MOTIONS = ("none", "rotary", "orbital")


def face_lattice(side: float, spacing: float) -> np.ndarray:
    """The centres (m x 2, m) of the square cells, at most `spacing` wide, that tile a
    square face of `side` centred on the origin: the points the patch is sampled at. Their
    count along a side is even, so that none lies on the face's centre lines (where the
    patch's fan of triangles often splits: a point on an edge goes to one side only)."""
    n = max(1, int(math.ceil(side / spacing - 1e-9)))
    n += n % 2
    c = (np.arange(n) + 0.5) * side / n - 0.5 * side
    X, Y = np.meshgrid(c, c)
    return np.column_stack([X.ravel(), Y.ravel()])


def patch_samples(triangles: np.ndarray, plane_xy: np.ndarray, points_xy: np.ndarray):
    """Where a patch is sampled: (triangle of each sample [m], barycentric weights [m, 3],
    area share [m]).

    triangles [t, 3, 3] (any frame) and plane_xy [t, 3, 2] (the same corners on the face's
    plane); points_xy [k, 2] the face's lattice on that plane. A lattice point samples the
    first triangle it lies in; a triangle's area is shared equally by its points, and one
    that holds none (a sliver, or a strip of the face's side seen edge on) is sampled at
    its centroid with all of it: the shares sum to the patch's area exactly."""
    count = len(triangles)
    if count == 0:
        return np.zeros(0, dtype=int), np.zeros((0, 3)), np.zeros(0)
    area = 0.5 * np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0],
                                         triangles[:, 2] - triangles[:, 0]), axis=1)
    a, e1, e2 = plane_xy[:, 0], plane_xy[:, 1] - plane_xy[:, 0], plane_xy[:, 2] - plane_xy[:, 0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    usable = np.abs(det) > 1e-14  # m²: a triangle seen edge on holds no lattice point
    safe = np.where(usable, det, 1.0)
    # The barycentric coordinates are affine in the point: (l1, l2) = M [x, y, 1]ᵀ for
    # each triangle, one matrix product over the whole lattice.
    c1, c2 = e2[:, 1] / safe, -e2[:, 0] / safe
    c3, c4 = -e1[:, 1] / safe, e1[:, 0] / safe
    M = np.concatenate([np.column_stack([c1, c2, -(a[:, 0] * c1 + a[:, 1] * c2)]),
                        np.column_stack([c3, c4, -(a[:, 0] * c3 + a[:, 1] * c4)])])
    L = M @ np.vstack([points_xy.T, np.ones(len(points_xy))])
    l1, l2 = L[:count], L[count:]
    eps = 1e-12
    inside = (l1 >= -eps) & (l2 >= -eps) & (l1 + l2 <= 1 + eps) & usable[:, None]
    hit = inside.any(axis=0)
    owner = np.argmax(inside[:, hit], axis=0)
    k = np.flatnonzero(hit)
    b1, b2 = l1[owner, k], l2[owner, k]
    held = np.bincount(owner, minlength=count)
    empty = np.flatnonzero(held == 0)
    owners = np.concatenate([owner, empty])
    weights = np.concatenate([np.column_stack([1.0 - b1 - b2, b1, b2]),
                              np.full((len(empty), 3), 1.0 / 3.0)])
    # Every lattice point carries the same share (the sampled triangles' area over their
    # points: a symmetric patch deposits symmetrically, whichever triangle an edge point
    # went to), an empty triangle all of its own.
    sampled = float(area[held > 0].sum())
    shares = np.concatenate([np.full(len(owner), sampled / max(len(owner), 1)), area[empty]])
    return owners, weights, shares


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
            amounts: np.ndarray):
    """Adds each amount to the cell of `volume` [ny, nx] its point (x, y) lies in (cells of
    side `cell` from the corner x0, y0; points past the edge land in the edge cells)."""
    ny, nx = volume.shape
    i = np.clip(np.floor((xy[:, 0] - x0) / cell).astype(int), 0, nx - 1)
    j = np.clip(np.floor((xy[:, 1] - y0) / cell).astype(int), 0, ny - 1)
    np.add.at(volume, (j, i), amounts)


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
