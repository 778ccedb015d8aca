"""The removal map's update of one contact patch, compiled (numba): core.preston's scan,
interpolation and deposit in one loop over the lattice's points, and the slivers' samples.

core.preston.patch_update is the numpy reference (the same points, the same arithmetic per
point), made of some fifty numpy calls per patch that cost more than the arithmetic on a
patch of a few dozen triangles and two thousand points. The sums here run in another order
(point by point rather than per cell in numpy's order), so the map agrees with numpy's to
rounding, not to the bit: tests/test_preston_kernel.py checks it at 1e-12 of the largest
cell on random patches. sliver_samples, which both paths use, is defined here, so that the
compiled code's disk cache is invalidated when it changes (numba checks a cache against
the file its functions are defined in).

numba is a dependency; where it cannot be imported, compile or cache (a numpy it does not
support, no writable cache directory, a cache file cut short), or with
DRAKE_POLISH_REMOVAL_KERNEL=numpy in the environment, the update takes the numpy path
(`available()` says which; a warning says why, once).
"""

import functools
import math
import os
import threading
import warnings

import numpy as np


def available() -> bool:
    """Whether the update runs compiled: not switched off by DRAKE_POLISH_REMOVAL_KERNEL=numpy,
    and the kernel compiled (on the first call: numba's import and the kernel's load from
    its cache, about a second; compiling it, a few seconds the first time on a machine)."""
    return os.environ.get("DRAKE_POLISH_REMOVAL_KERNEL") != "numpy" and _compiled() is not None


def sliver_bound(n: int) -> int:
    """The most samples sliver_samples gives a triangle on a face n lattice spacings wide:
    its diagonal, √2·n spacings, rounded up, with room to spare."""
    return 2 * n + 2


def sliver_samples(corners, plane, pitch, bary, fraction) -> int:
    """Where a triangle that holds no lattice point is sampled: k points along its longest
    edge, one per strip of the edge k-th long, k the edge's length on the face's plane over
    the lattice's pitch, rounded up. Each point is at its strip's centre of area along the
    edge, half way across the triangle there, and carries the strip's share of the area
    (exact: the width is piecewise linear along the edge). Returns k, having written the
    points' barycentric weights into bary [k, 3] and their shares (summing to 1) into
    fraction [k]; k = 1 (nothing written): the centroid, for a triangle no longer than the
    pitch.

    Why: a sliver the lattice misses (a thin strip of a coarse part's mesh under the face,
    or the face's side seen edge on) put whole at its centroid is a spot that a moving tool
    draws into a line along its pass. corners [3, 3]: the triangle (m, any frame: the
    widths are taken there); plane [3, 2]: the same corners on the face's plane; bary and
    fraction at least sliver_bound(n) long. Scalar code: the numpy path runs it as Python,
    the compiled update compiled."""
    longest, a = -1.0, 0
    for e in range(3):
        f = (e + 1) % 3
        d0 = corners[f, 0] - corners[e, 0]
        d1 = corners[f, 1] - corners[e, 1]
        d2 = corners[f, 2] - corners[e, 2]
        length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if length > longest:
            longest, a = length, e
    b, c = (a + 1) % 3, (a + 2) % 3
    # sqrt, not hypot: correctly rounded in Python and in the compiled code alike, so that
    # both count the same samples for an edge a whole number of spacings long.
    p0, p1 = plane[b, 0] - plane[a, 0], plane[b, 1] - plane[a, 1]
    k = min(int(math.ceil(math.sqrt(p0 * p0 + p1 * p1) / pitch)), bary.shape[0])
    if k <= 1 or not longest > 0:
        return 1
    L = longest
    u0, u1, u2 = ((corners[b, 0] - corners[a, 0]) / L, (corners[b, 1] - corners[a, 1]) / L,
                  (corners[b, 2] - corners[a, 2]) / L)
    w0, w1, w2 = (corners[c, 0] - corners[a, 0], corners[c, 1] - corners[a, 1],
                  corners[c, 2] - corners[a, 2])
    along = w0 * u0 + w1 * u1 + w2 * u2
    foot = min(max(along, 0.0), L)  # where the third corner stands over the edge
    r0, r1, r2 = w0 - along * u0, w1 - along * u1, w2 - along * u2
    height = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    total = 0.0
    for i in range(k):
        strip, s = _strip(i * L / k, (i + 1) * L / k, foot, L, height)
        bary[i, 0] = 0.0
        bary[i, 1] = 0.0
        bary[i, 2] = 0.0
        # Half way between the longest edge's point at s and the other edges' there.
        bary[i, a] += 0.5 * (1.0 - s / L)
        bary[i, b] += 0.5 * s / L
        if s <= foot:
            g = min(s / foot, 1.0)
            bary[i, a] += 0.5 * (1.0 - g)
        else:
            g = min((L - s) / (L - foot), 1.0)
            bary[i, b] += 0.5 * (1.0 - g)
        bary[i, c] += 0.5 * g
        fraction[i] = strip
        total += strip
    for i in range(k):
        fraction[i] = fraction[i] / total if total > 0 else 1.0 / k
    return k


def _strip(s0, s1, foot, L, height):
    """The triangle's area between s0 and s1 along its longest edge (length L, the third
    corner `height` off it at `foot`), and that area's centre along the edge (the middle
    where it has none): its width rises linearly to the foot and falls after it."""
    area, moment = 0.0, 0.0
    if foot > 0 and min(s1, foot) > s0:  # the width height·s/foot
        a, m = _linear_piece(s0, min(s1, foot), 0.0, height / foot)
        area, moment = area + a, moment + m
    if L > foot and s1 > max(s0, foot):  # the width height·(L - s)/(L - foot)
        a, m = _linear_piece(max(s0, foot), s1, height * L / (L - foot), -height / (L - foot))
        area, moment = area + a, moment + m
    if not area > 0:
        return area, 0.5 * (s0 + s1)
    # Within the strip: on a nearly degenerate triangle the moment's difference of large
    # terms can round its centre outside.
    return area, min(max(moment / area, s0), s1)


def _linear_piece(lo, hi, alpha, beta):
    """∫ w ds and ∫ s·w ds over [lo, hi] of the width w = alpha + beta·s."""
    return (alpha * (hi - lo) + beta * (hi * hi - lo * lo) / 2.0,
            alpha * (hi * hi - lo * lo) / 2.0 + beta * (hi ** 3 - lo ** 3) / 3.0)


def _scan(plane_xy, first, pitch, n):
    """The lattice's points inside each triangle, by scan lines half open in x and y
    (scan_rows's arithmetic): (each triangle's first row [t + 1], the rows' lattice row j,
    first column i0 and count of points, the points per triangle [t])."""
    count = plane_xy.shape[0]
    h = pitch
    row_start = np.zeros(count + 1, np.int64)
    rows_j = np.empty(count * (n + 1), np.int64)
    rows_i0 = np.empty(count * (n + 1), np.int64)
    rows_span = np.empty(count * (n + 1), np.int64)
    held = np.zeros(count, np.int64)
    U = np.empty((3, 2))
    r = 0
    for t in range(count):
        row_start[t] = r
        for c in range(3):
            U[c, 0] = (plane_xy[t, c, 0] - first) / h
            U[c, 1] = (plane_xy[t, c, 1] - first) / h
        e1x = plane_xy[t, 1, 0] - plane_xy[t, 0, 0]
        e1y = plane_xy[t, 1, 1] - plane_xy[t, 0, 1]
        e2x = plane_xy[t, 2, 0] - plane_xy[t, 0, 0]
        e2y = plane_xy[t, 2, 1] - plane_xy[t, 0, 1]
        # A triangle seen edge on (or degenerate) holds no point.
        if not abs(e1x * e2y - e1y * e2x) > 1e-6 * h * h:
            continue
        lo = min(U[0, 1], min(U[1, 1], U[2, 1]))
        hi = max(U[0, 1], max(U[1, 1], U[2, 1]))
        j0 = int(min(max(math.ceil(lo), 0.0), float(n)))
        j1 = int(min(max(math.ceil(hi), 0.0), float(n)))
        for j in range(j0, j1):
            y = float(j)
            x_lo, x_hi = math.inf, -math.inf
            for c in range(3):
                d = (c + 1) % 3
                P0, P1, Q1 = U[c, 0], U[c, 1], U[d, 1]
                if (P1 <= y) != (Q1 <= y):
                    x = P0 + (y - P1) * (U[d, 0] - P0) / (Q1 - P1)
                    x_lo = min(x_lo, x)
                    x_hi = max(x_hi, x)
            if not math.isfinite(x_lo):
                continue
            i0 = int(min(max(math.ceil(x_lo), 0.0), float(n)))
            i1 = int(min(max(math.ceil(x_hi), 0.0), float(n)))
            if i1 > i0:
                rows_j[r], rows_i0[r], rows_span[r] = j, i0, i1 - i0
                held[t] += i1 - i0
                r += 1
    row_start[count] = r
    return row_start, rows_j, rows_i0, rows_span, held


def _sample_and_deposit(corners, plane_xy, values, area, first, pitch, n, spread, volume):
    """Samples a patch at the face's lattice and deposits it: returns the volume deposited.

    corners [t, 3, 3]: the triangles (m); plane_xy [t, 3, 2]: the same corners on the face's
    plane; values [t, 3, 6]: at the corners, the point's cell (u, v: part frame, in cells
    from the grid's corner), its tangential sliding velocity (3) and k_p·p·dt; area [t]
    (m²); the lattice's first point, pitch and count (FaceLattice); spread: the pitch in
    cells; volume [ny, nx], added to in place. As patch_samples: the lattice points inside
    each triangle, the sampled triangles' area shared equally by their points, a triangle
    that holds none sampled along its longest edge (sliver_samples) with its whole area;
    each point's volume k_p·p·|v_t|·share over its square, shared by area among the cells
    it overlaps."""
    count = plane_xy.shape[0]
    ny, nx = volume.shape
    h = pitch
    row_start, rows_j, rows_i0, rows_span, held = _scan(plane_xy, first, pitch, n)
    m = 0
    sampled = 0.0
    for t in range(count):
        if held[t] > 0:
            m += held[t]
            sampled += area[t]
    share = sampled / max(m, 1)
    # Per triangle the affine coefficients of its six quantities (_affine_coefficients),
    # evaluated at its points, deposited.
    q0 = np.empty(6)
    qx = np.empty(6)
    qy = np.empty(6)
    q = np.empty(6)
    total = 0.0
    bary = np.empty((sliver_bound(n), 3))
    fraction = np.empty(sliver_bound(n))
    for t in range(count):
        if held[t] == 0:
            samples = sliver_samples(corners[t], plane_xy[t], pitch, bary, fraction)
            if samples == 1:  # the centroid
                for k in range(6):
                    q[k] = (values[t, 0, k] + values[t, 1, k] + values[t, 2, k]) / 3.0
                q[5] *= area[t]
                total += _deposit(volume, q, spread, nx, ny)
                continue
            for i in range(samples):
                for k in range(6):
                    q[k] = (bary[i, 0] * values[t, 0, k] + bary[i, 1] * values[t, 1, k]
                            + bary[i, 2] * values[t, 2, k])
                q[5] *= area[t] * fraction[i]
                total += _deposit(volume, q, spread, nx, ny)
            continue
        ax, ay = plane_xy[t, 0, 0], plane_xy[t, 0, 1]
        e1x, e1y = plane_xy[t, 1, 0] - ax, plane_xy[t, 1, 1] - ay
        e2x, e2y = plane_xy[t, 2, 0] - ax, plane_xy[t, 2, 1] - ay
        det = e1x * e2y - e1y * e2x
        k00, k01, k10, k11 = e2y / det, -e1y / det, -e2x / det, e1x / det
        for k in range(6):
            d1 = values[t, 1, k] - values[t, 0, k]
            d2 = values[t, 2, k] - values[t, 0, k]
            gx = k00 * d1 + k01 * d2
            gy = k10 * d1 + k11 * d2
            qx[k], qy[k] = gx, gy
            q0[k] = values[t, 0, k] - (ax * gx + ay * gy)
        q0[5] *= share
        qx[5] *= share
        qy[5] *= share
        for row in range(row_start[t], row_start[t + 1]):
            py = first + rows_j[row] * h
            for i in range(rows_i0[row], rows_i0[row] + rows_span[row]):
                px = first + i * h
                for k in range(6):
                    q[k] = q0[k] + qx[k] * px + qy[k] * py
                total += _deposit(volume, q, spread, nx, ny)
    return total


def _patch_update(local, pressure, affine, kdt, first, pitch, n, spread, volume):
    """core.preston.patch_update's (total, force, Σ p·A·|v_t| at the centroids), the same
    arithmetic loop by loop: each triangle's normal and area, its corners' values (the
    cell, the velocity less its normal part, k_p·p·dt), then _sample_and_deposit. The
    lattice as FaceLattice's first, pitch and n."""
    count = local.shape[0]
    values = np.empty((count, 3, 6))
    plane_xy = np.empty((count, 3, 2))
    area = np.empty(count)
    force = 0.0
    face_volume = 0.0
    for t in range(count):
        ax, ay, az = local[t, 1, 0] - local[t, 0, 0], local[t, 1, 1] - local[t, 0, 1], \
            local[t, 1, 2] - local[t, 0, 2]
        bx, by, bz = local[t, 2, 0] - local[t, 0, 0], local[t, 2, 1] - local[t, 0, 1], \
            local[t, 2, 2] - local[t, 0, 2]
        cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        double_area = math.sqrt(cx * cx + cy * cy + cz * cz)
        scale = double_area if double_area > 0 else 1.0
        nx_, ny_, nz_ = cx / scale, cy / scale, cz / scale
        area[t] = 0.5 * double_area
        sx, sy, sz = 0.0, 0.0, 0.0
        for c in range(3):
            plane_xy[t, c, 0], plane_xy[t, c, 1] = local[t, c, 0], local[t, c, 1]
            for j in range(5):
                values[t, c, j] = (local[t, c, 0] * affine[0, j] + local[t, c, 1] * affine[1, j]
                                   + local[t, c, 2] * affine[2, j] + affine[3, j])
            values[t, c, 5] = kdt * pressure[t, c]
            normal_part = values[t, c, 2] * nx_ + values[t, c, 3] * ny_ + values[t, c, 4] * nz_
            values[t, c, 2] -= normal_part * nx_
            values[t, c, 3] -= normal_part * ny_
            values[t, c, 4] -= normal_part * nz_
            sx += values[t, c, 2]
            sy += values[t, c, 3]
            sz += values[t, c, 4]
        p_c = (pressure[t, 0] + pressure[t, 1] + pressure[t, 2]) / 3.0
        sx, sy, sz = sx / 3.0, sy / 3.0, sz / 3.0
        force += p_c * area[t]
        face_volume += p_c * area[t] * math.sqrt(sx * sx + sy * sy + sz * sz)
    total = _sample_and_deposit(local, plane_xy, values, area, first, pitch, n, spread,
                                volume)
    return total, force, face_volume


def _deposit(volume, q, spread, nx, ny):
    """One sample's volume k_p·p·|v_t|·share (q: u, v, v_t, k_p·p·dt·share) over its square
    (`spread` cells wide), shared by area among the cells it overlaps (deposit_cells)."""
    amount = math.sqrt(q[2] * q[2] + q[3] * q[3] + q[4] * q[4]) * q[5]
    if spread > 0:
        lu, lv = q[0] - 0.5 * spread, q[1] - 0.5 * spread
        fu, fv = math.floor(lu), math.floor(lv)
        su = min(fu + 1.0 - lu, spread) / spread
        sv = min(fv + 1.0 - lv, spread) / spread
        iu, iv = int(fu), int(fv)
        _add(volume, iu, iv, amount * su * sv, nx, ny)
        _add(volume, iu + 1, iv, amount * (1 - su) * sv, nx, ny)
        _add(volume, iu, iv + 1, amount * su * (1 - sv), nx, ny)
        _add(volume, iu + 1, iv + 1, amount * (1 - su) * (1 - sv), nx, ny)
    else:
        _add(volume, int(q[0]), int(q[1]), amount, nx, ny)
    return amount


def _add(volume, i, j, amount, nx, ny):
    """Into the cell (i, j), clipped to the grid (a point past its edge lands in the edge
    cell)."""
    volume[min(max(j, 0), ny - 1), min(max(i, 0), nx - 1)] += amount


_LOCK = threading.Lock()
_NAMES = ("sliver_bound", "_linear_piece", "_strip", "sliver_samples", "_add", "_deposit",
          "_scan", "_sample_and_deposit", "_patch_update")
_PYTHON = {}  # their Python definitions, compiled in their place (and restored on failure)


@functools.lru_cache(maxsize=None)
def _compiled():
    """The kernel compiled and run once on a small patch (so that a run does not compile in
    its middle), or None where numba cannot import, compile or cache it (warned once). The
    functions are compiled in place of their Python definitions: a compiled function calls
    the others by their module names. Cached on disk beside this file (or in numba's cache
    directory where that is not writable); without a cache where neither can be used or
    the cache cannot be read."""
    with _LOCK:  # a sweep's threads may start together
        try:
            import numba
        except Exception as error:  # ImportError, or a numba broken on this numpy
            return _without(error)
        failure = None
        for cache in (True, False):
            try:
                for name in _NAMES:
                    _PYTHON.setdefault(name, globals()[name])
                    globals()[name] = numba.njit(cache=cache, nogil=True)(_PYTHON[name])
                _warm_up(globals()["_patch_update"])
                return globals()["_patch_update"]
            except Exception as error:  # no cache location, a cache file cut short
                failure = error
        return _without(failure)


def _without(error):
    globals().update(_PYTHON)
    warnings.warn(f"the removal map's compiled update is not available ({error!r}): it runs "
                  "in numpy, several times slower", RuntimeWarning, stacklevel=3)
    return None


def _warm_up(kernel):
    """One call on a patch of a triangle and a sliver, with the argument types of a run's."""
    local = np.array([[[0.0, 0.0, 0.0], [0.004, 0.0, 0.0], [0.0, 0.004, 0.0]],
                      [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.005, 1e-4, 0.0]]])
    kernel(local, np.ones((2, 3)), np.zeros((4, 5)), 1.0, -0.002, 0.001, 5, 0.5,
           np.zeros((2, 2)))


def patch_update(local, pressure, affine, kdt, sampler, spread, volume):
    """core.preston.patch_update, compiled (the same arguments and results). Where the kernel
    is not available (available() is False) a RuntimeError says to call that one."""
    kernel = _compiled()
    if kernel is None:
        raise RuntimeError("the removal map's compiled update is not available (its warning "
                           "says why): call drake_polish.core.preston.patch_update")
    lattice = sampler.lattice
    total, force, face = kernel(
        np.ascontiguousarray(local, dtype=float), np.ascontiguousarray(pressure, dtype=float),
        np.ascontiguousarray(affine, dtype=float), float(kdt), float(lattice.first),
        float(lattice.pitch), int(lattice.n), float(spread), volume)
    return float(total), float(force), float(face)
