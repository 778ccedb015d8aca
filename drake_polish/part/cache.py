"""The generated parts' files: part.vtk (collision), part.obj (visual: the 3 mm sheet) and
part.sdf (a model named `plate`, body `plate`, like the flat plate's), written once per
parameter set into a cache folder; for a user's file also surface.npz and report.json (its
simulated surface and what became of the file: read back instead of resampling again).

The cache is DRAKE_POLISH_CACHE (default ~/.cache/drake_polish), or a per-user folder under
the system's temporary folder if that cannot be written. Each part is generated into a
scratch folder and renamed into place, so concurrent workers of a sweep never read half a
file. Only `part_model_file` writes; loading a scenario never calls it.
"""

import dataclasses
import json
import shutil
import tempfile
from pathlib import Path
from typing import Optional

import numpy as np

from drake_polish.errors import ConfigError
from drake_polish.part.config import PartConfig
from drake_polish.part.mesh import (grid_surface, part_sdf, sheet_inertia, sheet_obj,
                                    shell_tetrahedra, tetrahedra_volumes, write_vtk)
from drake_polish.part.store import cache_dir, cache_parents, cached_model_file, part_key
from drake_polish.part.surface import part_surface
from drake_polish.part.user import check_tolerance, user_tetrahedra


def _generate(config: PartConfig, half_size: float, folder: Path):
    """Writes part.vtk, part.obj and part.sdf into `folder`."""
    surface = part_surface(config, half_size)
    if config.shape == "mesh":
        vertices, triangles = surface.vertices, surface.triangles
        normals = surface.vertex_normals
    else:
        vertices, triangles = grid_surface(surface, config.grid_spacing(),
                                           edge_band=0.5 * config.depth)
        normals = np.array([surface.normal(x, y) for x, y, _ in vertices])
    if config.shape == "mesh" and Path(config.file).suffix.lower() == ".vtk":
        points, tets = user_tetrahedra(config)
        inverted = int(np.sum(tetrahedra_volumes(points, tets) <= 0))
        why = "Drake needs every tetrahedron of positive volume"
    else:
        points, tets, inverted = shell_tetrahedra(vertices, triangles, normals, config.depth)
        why = (f"the surface folds within the shell's depth {config.depth:g} m of itself: "
               f"a smaller station.part.depth or a gentler surface")
    if inverted:
        key = "file" if config.shape == "mesh" else "depth"
        raise ConfigError(f"{inverted} of {len(tets)} tetrahedra are inverted or flat ({why})",
                          key=key, value=getattr(config, key))
    write_vtk(folder / "part.vtk", points, tets)
    (folder / "part.obj").write_text(sheet_obj(vertices, triangles, normals))
    (folder / "part.sdf").write_text(part_sdf(*sheet_inertia(vertices, triangles)))
    if config.shape == "mesh":
        np.savez(folder / "surface.npz", vertices=vertices, triangles=triangles)
        (folder / "report.json").write_text(json.dumps(dataclasses.asdict(surface.report)))


def _scratch_folder():
    """A new scratch folder beside the cache's entries (the first of _cache_parents that
    can be written)."""
    for parent in cache_parents():
        try:
            parent.mkdir(parents=True, exist_ok=True)
            return parent, Path(tempfile.mkdtemp(prefix=".part-", dir=parent))
        except OSError:
            continue
    raise OSError(f"cannot write the part cache: {cache_dir()} (set DRAKE_POLISH_CACHE)")


def part_model_file(config: PartConfig, half_size: float) -> Optional[Path]:
    """The SDF of a curved part, generated once into the cache (None: the flat plate). A
    user's file whose simulated surface lies beyond station.part.tolerance of it is refused
    (ConfigError, key `tolerance`), cached or not."""
    if not config.curved:
        return None
    if config.shape == "mesh":
        check_tolerance(config, part_surface(config, half_size).report)
    cached = cached_model_file(config, half_size)
    if cached is not None:
        return cached
    parent, scratch = _scratch_folder()
    folder = parent / part_key(config, half_size)
    try:
        _generate(config, half_size, scratch)
        scratch.rename(folder)
    except OSError:
        if not (folder / "part.sdf").is_file():  # not another process finishing it first
            shutil.rmtree(scratch, ignore_errors=True)
            raise
    except BaseException:
        shutil.rmtree(scratch, ignore_errors=True)
        raise
    shutil.rmtree(scratch, ignore_errors=True)
    return folder / "part.sdf"


__all__ = ["cache_dir", "cached_model_file", "part_model_file"]
