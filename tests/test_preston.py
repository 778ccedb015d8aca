"""core.preston's fast paths against straightforward references: the scan lines (scan_rows)
give patch_samples's points bit for bit, PatchSampler interpolates what patch_samples's
weights and shares give, deposit_cells puts every amount where floor and clip put it."""

import numpy as np
import pytest

from drake_polish.core.preston import (PatchSampler, deposit_cells, face_lattice,
                                       patch_samples, scan_rows)

LATTICE = face_lattice(0.043, 0.001)


def _reference_rows(plane_xy, lattice):
    """The scan written out: every row of every triangle against its three edges."""
    h, n = lattice.pitch, lattice.n
    U = (plane_xy - lattice.first) / h
    j0 = np.clip(np.ceil(U[..., 1].min(axis=1)), 0, n).astype(int)
    j1 = np.clip(np.ceil(U[..., 1].max(axis=1)), 0, n).astype(int)
    e1, e2 = plane_xy[:, 1] - plane_xy[:, 0], plane_xy[:, 2] - plane_xy[:, 0]
    seen = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]) > 1e-6 * h * h
    tri, j, i0, span = [], [], [], []
    for t in range(len(plane_xy)):
        for row in range(j0[t], j1[t]) if seen[t] else ():
            y, xs = float(row), []
            for c in range(3):
                (px, py), (qx, qy) = U[t, c], U[t, (c + 1) % 3]
                if (py <= y < qy) or (qy <= y < py):
                    xs.append(px + (y - py) * (qx - px) / (qy - py))
            lo = min(max(np.ceil(min(xs, default=np.inf)), 0), n)
            hi = min(max(np.ceil(max(xs, default=-np.inf)), 0), n)
            tri.append(t), j.append(row), i0.append(int(lo)), span.append(max(int(hi) - int(lo), 0))
    return [np.array(a, dtype=int) for a in (tri, j, i0, span)]


def _patches(rng, count):
    """Random patches: scattered triangles, corners on the lattice's points and half way
    between them (edges through points, rows through corners), and fans sharing edges."""
    for trial in range(count):
        t = int(rng.integers(1, 25))
        kind = trial % 4
        if kind == 0:
            yield rng.uniform(-0.03, 0.03, (t, 3, 2))
        elif kind in (1, 2):
            step = LATTICE.pitch / kind
            yield LATTICE.first + step * rng.integers(-4, 50 * kind, (t, 3, 2)).astype(float)
        else:
            angles = np.sort(rng.uniform(0, 2 * np.pi, t))
            ring = rng.uniform(-0.004, 0.004, 2) + 0.025 * np.column_stack(
                [np.cos(angles), np.sin(angles)])
            centre = np.broadcast_to(rng.uniform(-0.003, 0.003, 2), (t, 2))
            yield np.stack([centre, ring, np.roll(ring, -1, axis=0)], axis=1)


def test_the_scan_gives_the_references_rows_bit_for_bit():
    rng = np.random.default_rng(3)
    for plane_xy in _patches(rng, 200):
        for fast, slow in zip(scan_rows(plane_xy, LATTICE), _reference_rows(plane_xy, LATTICE)):
            np.testing.assert_array_equal(fast, slow)


def test_the_sampler_interpolates_what_patch_samples_weights_give():
    rng = np.random.default_rng(4)
    sampler = PatchSampler(LATTICE)
    patches = list(_patches(rng, 40))
    # A sliver and a strip seen edge on: sampled along their longest edges, after the
    # points (21 and 5 samples).
    patches.append(np.array([[[0.0, -0.005], [0.02, -0.005], [0.02, -0.00499]],
                             [[0.0, 0.01], [0.0, 0.015], [0.0, 0.015]],
                             [[-0.01, -0.01], [0.01, -0.01], [0.0, 0.01]]]))
    for plane_xy in patches:
        t = len(plane_xy)
        triangles = np.concatenate([plane_xy, rng.uniform(-1e-3, 1e-3, (t, 3, 1))], axis=2)
        area = rng.uniform(1e-6, 1e-4, t)
        values = rng.uniform(-2.0, 2.0, (t, 3, 4))
        owner, weights, shares = patch_samples(triangles, plane_xy, LATTICE, area)
        expected = np.einsum("mk,mkc->cm", weights, values[owner])
        expected[3] *= shares
        got = sampler.sample(plane_xy, values, area, share_row=3, corners=triangles)
        assert got.shape == expected.shape
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-11)


def test_deposit_cells_puts_each_amount_where_floor_and_clip_put_it():
    rng = np.random.default_rng(5)
    volume, reference = np.zeros((7, 9)), np.zeros((7, 9))
    uv = rng.uniform(-3.0, 12.0, (2, 500))
    uv[:, :4] = [[-0.5, -1.0, 8.999, 9.0], [0.0, -0.0, 6.5, 7.0]]  # the edges' own cases
    amounts = rng.uniform(0.0, 1.0, 500)
    deposit_cells(volume, uv, amounts)
    i = np.clip(np.floor(uv[0]).astype(int), 0, 8)
    j = np.clip(np.floor(uv[1]).astype(int), 0, 6)
    np.add.at(reference, (j, i), amounts)
    np.testing.assert_allclose(volume, reference, rtol=1e-13, atol=0)
    assert volume.sum() == pytest.approx(amounts.sum(), rel=1e-13)
