"""core.preston_kernel, the compiled patch update, against core.preston.patch_update (numpy,
the reference): the same map and totals to rounding on random patches (slivers, triangles
past the lattice, corners on its points, patches past the grid's edge), with and without the
spread; the environment switch."""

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
    else:  # slivers: long and thinner than the lattice's pitch, and some seen edge on
        start = rng.uniform(-0.02, 0.02, (t, 1, 2))
        along = rng.uniform(-0.02, 0.02, (t, 1, 2))
        across = rng.uniform(-4e-4, 4e-4, (t, 1, 2)) * (rng.random((t, 1, 1)) > 0.2)
        xy = np.concatenate([start, start + along, start + 0.5 * along + across], axis=1)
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
    for trial in range(150):
        local, pressure, affine = _patch(rng, trial % 3)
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
