"""Where the part cache is and what it holds, read only: the key of a part's surface and
mesh (its parameters, a file by its contents, and the generator's own source), and a user's
file's simulated surface read back (drake_polish.part.cache writes them).
"""

import dataclasses
import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Optional

import numpy as np

from drake_polish.part.config import PartConfig
from drake_polish.part.user import PartReport

# The generator's own source: a change to it never reuses an older mesh.
_GENERATOR_SHA = hashlib.sha256(b"".join(
    (Path(__file__).parent / name).read_bytes()
    for name in ("config.py", "surface.py", "mesh.py", "cache.py", "store.py", "user.py",
                 "resample.py", "grid.py", "locate.py", "cad.py"))).hexdigest()[:16]


def cache_dir() -> Path:
    """The part cache: DRAKE_POLISH_CACHE/parts (default ~/.cache/drake_polish/parts)."""
    return Path(os.environ.get("DRAKE_POLISH_CACHE",
                               Path.home() / ".cache" / "drake_polish")) / "parts"


def surface_key(config: PartConfig, half_size: float) -> str:
    """What identifies a part's surface and mesh: its parameters (a file by its contents)
    and the footprint."""
    fields = dataclasses.asdict(config)
    if config.shape != "mesh":
        fields["resolution"] = list(config.grid_spacing())
        fields["tolerance"] = None  # a generated shape is not fitted to anything
    elif fields["resolution"] is None:
        fields["resolution"] = "auto"
    fields["axial_resolution"] = None
    fields["file"] = None
    if config.shape == "mesh":
        fields["file_sha"] = hashlib.sha256(Path(config.file).read_bytes()).hexdigest()
    fields["half_size"] = half_size
    return hashlib.sha256(json.dumps(fields, sort_keys=True).encode()).hexdigest()[:16]


def part_key(config: PartConfig, half_size: float) -> str:
    """The cache folder's name of a part: its surface's key and the generator's source."""
    return hashlib.sha256(f"{surface_key(config, half_size)}:{_GENERATOR_SHA}".encode()
                          ).hexdigest()[:16]


def cache_parents():
    """Where parts are cached: cache_dir(), else (not writable) a per-user folder under the
    system's temporary folder."""
    return (cache_dir(),
            Path(tempfile.gettempdir()) / f"drake_polish-cache-{os.getuid()}" / "parts")


def cached_folder(config: PartConfig, half_size: float) -> Optional[Path]:
    key = part_key(config, half_size)
    for parent in cache_parents():
        if (parent / key / "part.sdf").is_file():
            return parent / key
    return None


def cached_surface(config: PartConfig, half_size: float):
    """(vertices, triangles, PartReport) of a user's file's simulated surface if the cache
    holds it (None: not yet, or not a user's file); reads only."""
    if config.shape != "mesh":
        return None
    folder = cached_folder(config, half_size)
    if folder is None or not (folder / "surface.npz").is_file():
        return None
    try:
        with np.load(folder / "surface.npz") as data:
            vertices, triangles = data["vertices"], data["triangles"]
        report = PartReport(**json.loads((folder / "report.json").read_text()))
    except (OSError, ValueError, KeyError, TypeError):
        return None  # half-removed or from elsewhere: made again
    return vertices, triangles, report


def cached_model_file(config: PartConfig, half_size: float) -> Optional[Path]:
    """The part's SDF if it is in the cache already (None: not yet, or the flat plate)."""
    if not config.curved:
        return None
    folder = cached_folder(config, half_size)
    return None if folder is None else folder / "part.sdf"


__all__ = ["cache_dir", "cache_parents", "cached_folder", "cached_model_file",
           "cached_surface", "part_key", "surface_key"]
