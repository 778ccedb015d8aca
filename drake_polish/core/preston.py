"""Preston's law on a grid (numpy only): the depth a contact patch removes, deposited on the
cells it covers.

    ḣ = k_p · p · |v_t|      (depth rate along the normal, m/s; k_p in m²/N, p in Pa,
                              v_t the sliding speed against the part, m/s)

A patch is a set of triangles (a hydroelastic contact surface's faces, fanned) each with its
pressure. Each triangle is filled with a lattice of sample points, each carrying an equal
share of its area, and each point's volume k_p·p·|v_t(point)|·(area share)·dt lands in the
grid cell it falls in: the grid neither creates nor loses material (a point past the grid's
edge lands in the edge cell), and a sliding speed that varies over the patch (a spinning
pad) is resolved within each face.
"""

import functools
import math

import numpy as np

TOOL_MOTIONS = ("none", "rotary", "orbital")


@functools.lru_cache(maxsize=64)
def lattice(n: int) -> np.ndarray:
    """Barycentric weights (k x 3) of the centres of the n² equal sub-triangles of a triangle
    (k = n²): the points that share its area equally."""
    points = []
    for i in range(n):
        for j in range(n - i):
            # The upright sub-triangle with corner (i, j) and, but on the last row, the
            # inverted one beside it: both have area 1/n² of the whole.
            points.append(((i + 1 / 3) / n, (j + 1 / 3) / n))
            if j < n - i - 1:
                points.append(((i + 2 / 3) / n, (j + 2 / 3) / n))
    a = np.array(points)
    weights = np.column_stack([1.0 - a[:, 0] - a[:, 1], a[:, 0], a[:, 1]])
    weights.flags.writeable = False  # shared by every call (cached)
    return weights


def subdivisions(triangles: np.ndarray, cell: float, cap: int = 48) -> np.ndarray:
    """Per triangle, the lattice divisions that put its sample points at most half a cell
    apart (1..cap)."""
    if len(triangles) == 0:
        return np.zeros(0, dtype=int)
    edges = np.linalg.norm(triangles - np.roll(triangles, 1, axis=1), axis=2).max(axis=1)
    return np.clip(np.ceil(edges / (0.5 * cell)), 1, cap).astype(int)


def sample_points(triangles: np.ndarray, divisions: np.ndarray):
    """(points [m, 3], area share [m], triangle of each point [m]) of triangles [t, 3, 3],
    each on its own lattice (`divisions` per triangle, grouped so that numpy does the work)."""
    area = 0.5 * np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0],
                                         triangles[:, 2] - triangles[:, 0]), axis=1)
    points, shares, owners = [], [], []
    for n in np.unique(divisions):
        chosen = np.flatnonzero(divisions == n)
        weights = lattice(int(n))
        points.append(np.einsum("kj,tjd->tkd", weights, triangles[chosen]).reshape(-1, 3))
        shares.append(np.repeat(area[chosen] / len(weights), len(weights)))
        owners.append(np.repeat(chosen, len(weights)))
    if not points:
        return np.zeros((0, 3)), np.zeros(0), np.zeros(0, dtype=int)
    return np.concatenate(points), np.concatenate(shares), np.concatenate(owners)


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
