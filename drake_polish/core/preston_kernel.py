"""The removal map's sample of one contact patch, compiled (numba): core.preston's scan,
interpolation and deposit in one loop over the lattice's points.

It computes what PatchSampler.sample, the amounts and deposit_cells compute together in
RemovalAccumulator's update (the same points, the same arithmetic per point), without their
fifty-odd numpy calls per patch, which cost more than the arithmetic on a patch of a few
dozen triangles and two thousand points. The sums run in another order (point by point
rather than per cell in numpy's order), so the map agrees with the numpy path to rounding,
not to the bit: tests/test_preston_kernel.py checks it at 1e-12 of the largest cell on
random patches, and scripts/removal_update_bench.py --compare on whole runs.

numba is a dependency; where it cannot be imported (a Python numba does not support yet),
or with DRAKE_POLISH_REMOVAL_KERNEL=numpy in the environment, the update takes the numpy
path (`available()` says which).
"""

import functools
import importlib.util
import math
import os
import threading

import numpy as np

from drake_polish.core.preston import SLIVER_SAMPLES_MAX, sliver_samples


def available() -> bool:
    """Whether the update uses the compiled sample: numba is installed and not switched off
    by DRAKE_POLISH_REMOVAL_KERNEL=numpy."""
    return os.environ.get("DRAKE_POLISH_REMOVAL_KERNEL") != "numpy" and _installed()


@functools.lru_cache(maxsize=None)
def _installed() -> bool:
    return importlib.util.find_spec("numba") is not None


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
    plane; values [t, 3, 6]: at
    the corners, the point's cell (u, v: part frame, in cells from the grid's corner), its
    tangential sliding velocity (3) and k_p·p·dt; area [t] (m²); the lattice's first point,
    pitch and count (FaceLattice); spread: the pitch in cells; volume [ny, nx], added to in
    place. As patch_samples: the lattice points inside each triangle, the sampled
    triangles' area shared equally by their points, a triangle that holds none sampled
    along its longest edge (sliver_samples) with its whole area; each point's volume
    k_p·p·|v_t|·share over its square, shared by area among the cells it overlaps."""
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
    bary = np.empty((SLIVER_SAMPLES_MAX, 3))
    fraction = np.empty(SLIVER_SAMPLES_MAX)
    for t in range(count):
        if held[t] == 0:
            samples = sliver_samples(corners[t], plane_xy[t], pitch, bary, fraction)
            if samples == 1:  # the centroid
                for k in range(6):
                    q[k] = (values[t, 0, k] + values[t, 1, k] + values[t, 2, k]) / 3.0
                q[5] *= area[t]
                total += _deposit(volume, q, spread, nx, ny)
            for i in range(samples if samples > 1 else 0):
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


@functools.lru_cache(maxsize=None)
def _compiled():
    """The kernel, compiled on first use (a few seconds, then cached on disk beside this
    file, or in numba's cache directory where that is not writable). The functions are
    compiled in place of their Python definitions: a compiled function calls the others
    by their module names (once, under a lock: a sweep's threads may start together)."""
    import numba
    with _LOCK:
        names = ("sliver_samples", "_add", "_deposit", "_scan", "_sample_and_deposit",
                 "_patch_update")
        for name in names:
            if not isinstance(globals()[name], numba.core.dispatcher.Dispatcher):
                globals()[name] = numba.njit(cache=True)(globals()[name])
        return globals()["_patch_update"]


def patch_update(local, pressure, affine, kdt, sampler, spread, volume):
    """core.preston.patch_update, compiled (the same arguments and results; volume must be a
    C-contiguous float array)."""
    lattice = sampler.lattice
    total, force, face = _compiled()(
        np.ascontiguousarray(local, dtype=float), np.ascontiguousarray(pressure, dtype=float),
        np.ascontiguousarray(affine, dtype=float), float(kdt), float(lattice.first),
        float(lattice.pitch), int(lattice.n), float(spread), volume)
    return float(total), float(force), float(face)
