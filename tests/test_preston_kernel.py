"""core.preston_kernel, the compiled patch update, against core.preston.patch_update (numpy,
the reference): the same map and totals to rounding on random patches (slivers, triangles
past the lattice, corners on its points, slivers a whole number of spacings long, patches
past the grid's edge), with and without the spread; the slivers' samples; the environment
switch and the fallback without numba."""

import sys

import numpy as np
import pytest

from drake_polish.core import preston_kernel
from drake_polish.core.preston import PatchSampler, face_lattice, patch_update

SAMPLER = PatchSampler(face_lattice(0.043, 0.001))
RTOL = 1e-12


def _patch(rng, kind):
    """(local [t, 3, 3], pressure [t, 3], affine [4, 5]) of one random patch."""
    t = int(rng.integers(1, 40))
    if kind == 0:  # scattered, some past the face
        xy = rng.uniform(-0.03, 0.03, (t, 3, 2))
    elif kind == 1:  # corners on the lattice's points and half way between them
        lattice = SAMPLER.lattice
        xy = lattice.first + 0.5 * lattice.pitch * rng.integers(-4, 90, (t, 3, 2))
    elif kind == 2:  # slivers: long and thinner than the lattice's pitch, some seen edge on
        start = rng.uniform(-0.02, 0.02, (t, 1, 2))
        along = rng.uniform(-0.02, 0.02, (t, 1, 2))
        across = rng.uniform(-4e-4, 4e-4, (t, 1, 2)) * (rng.random((t, 1, 1)) > 0.2)
        xy = np.concatenate([start, start + along, start + 0.5 * along + across], axis=1)
    else:  # slivers along the lattice's rows, a whole number of spacings long
        pitch = SAMPLER.lattice.pitch
        start = SAMPLER.lattice.first + pitch * (rng.integers(0, 20, (t, 1, 2)) + [0, 0.5])
        along = np.zeros((t, 1, 2))
        along[..., 0] = pitch * rng.integers(2, 20, (t, 1))
        across = np.zeros((t, 1, 2))
        across[..., 1] = rng.uniform(1e-5, 3e-4, (t, 1))
        xy = np.concatenate([start, start + along, start + rng.random() * along + across],
                            axis=1)
    z = rng.uniform(-2e-4, 2e-4, (t, 3, 1))
    local = np.concatenate([xy, z], axis=2)
    pressure = rng.uniform(0.0, 3e4, (t, 3))
    affine = rng.normal(size=(4, 5))
    # The cell: a rotation of the face's plane into the part frame, in 2 mm cells, placed
    # so that some patches cross the grid's edge.
    angle = rng.uniform(0, 2 * np.pi)
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    affine[:2, :2] = rotation.T / 0.002
    affine[2, :2] = 0.0
    affine[3, :2] = rng.uniform(-5, 45, 2)
    affine[:, 2:] *= 0.05
    return local, pressure, affine


@pytest.mark.parametrize("spread", [0.5, 0.0])
def test_the_kernel_gives_numpys_map_and_totals_to_rounding(spread):
    rng = np.random.default_rng(11)
    for trial in range(200):
        local, pressure, affine = _patch(rng, trial % 4)
        maps, results = [], []
        for update in (patch_update, preston_kernel.patch_update):
            volume = np.zeros((30, 40))
            results.append(update(local, pressure, affine, 2.7e-11, SAMPLER, spread, volume))
            maps.append(volume)
        scale = np.abs(maps[0]).max()
        assert scale > 0
        np.testing.assert_allclose(maps[1], maps[0], rtol=0, atol=RTOL * scale)
        np.testing.assert_allclose(results[1], results[0], rtol=RTOL, atol=0)
        # What was deposited is the map's (nothing lost past the grid's edge).
        assert results[1][0] == pytest.approx(maps[1].sum(), rel=1e-12)


def test_the_environment_switches_the_kernel_off(monkeypatch):
    monkeypatch.setenv("DRAKE_POLISH_REMOVAL_KERNEL", "numpy")
    assert not preston_kernel.available()
    monkeypatch.delenv("DRAKE_POLISH_REMOVAL_KERNEL")
    assert preston_kernel.available()  # numba is a dependency


@pytest.mark.parametrize("foot", [0.02, 0.5, 0.98])
def test_a_slivers_samples_lie_inside_it_and_carry_its_area_about_its_centroid(foot):
    """A 30 mm sliver 0.3 mm wide, its third corner over `foot` of its length: 30 samples,
    inside it, their shares summing to 1 and centred on the centroid along the edge (the
    strips' exact areas and centres); across it, within a tenth of its width."""
    corners = np.array([[0.0, 0.0, 0.0], [0.03, 0.0, 0.0], [0.03 * foot, 3e-4, 1e-5]])
    bound = preston_kernel.sliver_bound(SAMPLER.lattice.n)
    bary, fraction = np.empty((bound, 3)), np.empty(bound)
    k = preston_kernel.sliver_samples(corners, corners[:, :2], 0.001, bary, fraction)
    assert k == 30
    assert (bary[:k] >= -1e-12).all() and np.allclose(bary[:k].sum(axis=1), 1.0)
    assert fraction[:k].sum() == pytest.approx(1.0, rel=1e-12) and (fraction[:k] >= 0).all()
    centre = fraction[:k] @ (bary[:k] @ corners)
    assert centre[0] == pytest.approx(corners[:, 0].mean(), abs=1e-9)
    assert centre[1] == pytest.approx(corners[:, 1].mean(), abs=3e-5)
    # No longer than the spacing: the centroid (1).
    short = np.array([[0.0, 0.0, 0.0], [0.0009, 0.0, 0.0], [0.0004, 1e-5, 0.0]])
    assert preston_kernel.sliver_samples(short, short[:, :2], 0.001, bary, fraction) == 1


def test_without_numba_the_kernel_is_not_available_and_recovers_with_it(monkeypatch):
    assert preston_kernel.available()  # compiled: the functions are numba's
    assert hasattr(preston_kernel.sliver_samples, "py_func")
    local, pressure, affine = _patch(np.random.default_rng(2), 2)
    preston_kernel._compiled.cache_clear()
    try:
        with monkeypatch.context() as patched:
            patched.setitem(sys.modules, "numba", None)  # import numba raises ImportError
            with pytest.warns(RuntimeWarning, match="runs in numpy"):
                assert not preston_kernel.available()
            # Its Python definitions again; the compiled entry point says what to call.
            assert not hasattr(preston_kernel.sliver_samples, "py_func")
            volume = np.zeros((30, 40))
            with pytest.raises(RuntimeError, match="core.preston.patch_update"):
                preston_kernel.patch_update(local, pressure, affine, 2.7e-11, SAMPLER, 0.5,
                                            volume)
    finally:
        preston_kernel._compiled.cache_clear()
    assert preston_kernel.available() and hasattr(preston_kernel.sliver_samples, "py_func")
