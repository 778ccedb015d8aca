"""Where points fall in a triangulated height field (x, y), vectorised: `locate` and
`heights_at`, for a user's file of any size (a 200k-face file's lattice of samples in well
under a second)."""

import numpy as np

_CHUNK = 50_000  # points located at a time (bounds the memory of the candidate pairs)


def locate(vertices, triangles, points, tolerance: float = 1e-9):
    """(triangle, barycentric weights) of each point's x, y in a triangulated height field;
    triangle -1 where no triangle lies under the point. Vectorised: the triangles are
    bucketed on a square grid of about their size, each point tried against its bucket's."""
    v = np.asarray(vertices, dtype=float)[:, :2]
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    p = np.asarray(points, dtype=float)
    p = p.reshape(len(p), -1)[:, :2]
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    u, w = b - a, c - a
    det = u[:, 0] * w[:, 1] - w[:, 0] * u[:, 1]
    lo, hi = np.minimum(np.minimum(a, b), c), np.maximum(np.maximum(a, b), c)
    usable = np.abs(det) > 1e-14 * np.maximum(1e-300, ((hi - lo) ** 2).sum(axis=1))
    tri = np.full(len(p), -1, dtype=np.int64)
    weights = np.zeros((len(p), 3))
    if not usable.any() or len(p) == 0:
        return tri, weights
    cell = max(1.5 * float(np.median((hi - lo)[usable].max(axis=1))), 1e-9)
    origin = lo[usable].min(axis=0)
    keys, owners, width = _bucket_pairs(np.flatnonzero(usable), lo, hi, origin, cell)
    for start in range(0, len(p), _CHUNK):
        chunk = slice(start, start + _CHUNK)
        cells = np.floor((p[chunk] - origin) / cell).astype(np.int64)
        inside = np.all((cells >= 0) & (cells < width), axis=1)
        key = np.where(inside, cells[:, 0] * width[1] + cells[:, 1], -1)
        first, last = np.searchsorted(keys, key, "left"), np.searchsorted(keys, key, "right")
        count = np.where(inside, last - first, 0)
        point = np.repeat(np.arange(len(key)), count)
        cand = owners[np.repeat(first, count) + ranks(count)]
        q = p[chunk][point] - a[cand]
        w1 = (q[:, 0] * w[cand, 1] - w[cand, 0] * q[:, 1]) / det[cand]
        w2 = (u[cand, 0] * q[:, 1] - q[:, 0] * u[cand, 1]) / det[cand]
        bary = np.stack([1.0 - w1 - w2, w1, w2], axis=1)
        score = bary.min(axis=1)
        order = np.lexsort((-score, point))
        heads = order[np.r_[True, point[order][1:] != point[order][:-1]]] if len(order) else order
        good = heads[score[heads] >= -tolerance]
        tri[start + point[good]] = cand[good]
        weights[start + point[good]] = bary[good]
    return tri, weights


def ranks(count):
    """0, 1, ..., count[i] - 1 for each i, concatenated."""
    total = int(count.sum())
    return np.arange(total) - np.repeat(np.cumsum(count) - count, count)


def _bucket_pairs(ids, lo, hi, origin, cell):
    """(cell keys sorted, the triangle of each, grid width) of every (triangle, cell) its
    bounding box overlaps."""
    i0 = np.floor((lo[ids] - origin) / cell).astype(np.int64)
    i1 = np.floor((hi[ids] - origin) / cell).astype(np.int64)
    width = i1.max(axis=0) + 1
    span = i1 - i0 + 1
    count = span[:, 0] * span[:, 1]
    rank = ranks(count)
    owner = np.repeat(ids, count)
    sx = np.repeat(span[:, 1], count)
    ci = np.repeat(i0[:, 0], count) + rank // sx
    cj = np.repeat(i0[:, 1], count) + rank % sx
    key = ci * width[1] + cj
    order = np.argsort(key, kind="stable")  # a bucket's triangles in increasing order
    return key[order], owner[order], width


def heights_at(vertices, triangles, points) -> np.ndarray:
    """The height field's z at each point's x, y (NaN where no triangle lies under it)."""
    tri, w = locate(vertices, triangles, points)
    z = np.asarray(vertices, dtype=float)[:, 2][np.asarray(triangles)[np.maximum(tri, 0)]]
    return np.where(tri >= 0, np.einsum("ij,ij->i", w, z), np.nan)


__all__ = ["heights_at", "locate", "ranks"]
