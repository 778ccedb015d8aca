"""The part prepared for a run (prepare_part), and what a run reports of it.

`prepare_part` is what building a station needs of the part: its model generated once into
the cache, its surface, and for a user's file the report of what became of the file (a
simulated surface beyond station.part.tolerance of the file is refused here, in one line
naming the key and the value). `part_deviation_mm` is the metric a run records
(metrics.json's `part_deviation_mm`), `part_warnings` what a scenario's checks say.
"""

import dataclasses
import math
from pathlib import Path
from typing import List, Optional

from drake_polish.part.cache import part_model_file
from drake_polish.part.config import PartConfig
from drake_polish.part.surface import Surface, part_surface
from drake_polish.part.user import PartReport


@dataclasses.dataclass
class PreparedPart:
    """The part ready to build.

    Attributes:
        model_file (-): the generated SDF (None: the flat plate).
        surface (-): the working surface (drake_polish.part.Surface; None: the flat plate).
        report (-): a user's file's PartReport (None: a generated shape or the flat plate).
    """
    model_file: Optional[Path]
    surface: Optional[Surface]
    report: Optional[PartReport]


def prepare_part(config: PartConfig, half_size: float) -> PreparedPart:
    """Generates the part's model into the cache (once) and returns it with its surface;
    ConfigError (key `tolerance`) for a user's file simulated beyond the tolerance."""
    model = part_model_file(config, half_size)  # refuses beyond the tolerance
    surface = part_surface(config, half_size)
    return PreparedPart(model, surface, getattr(surface, "report", None))


def part_deviation_mm(prepared) -> Optional[float]:
    """The deviation between a user's file's working surface and the simulated one (mm;
    the largest vertical gap, an upper bound on their Hausdorff distance): of a
    PreparedPart, a PartReport or a part's Surface (StationConfig.surface()). None for the
    flat plate and the generated shapes (nothing to deviate from)."""
    report = prepared
    if isinstance(prepared, PreparedPart):
        report = prepared.report
    elif isinstance(prepared, Surface) or prepared is None:
        report = getattr(prepared, "report", None)
    return None if report is None else float(report.deviation * 1e3)


def part_warnings(config: PartConfig, half_size: float) -> List[str]:
    """What runs but breaks a guideline, for a scenario's checks (each "key: words", the
    key relative to station.part): a surface file kept at its own triangles by `auto`
    because no grid within the rule and the tolerance has fewer, when they are more than a
    10 mm grid's (3,200 on the 400 mm footprint: a file that fine ran at 0.31 of the flat
    plate's pace)."""
    if not config.curved or config.shape != "mesh":
        return []
    surface = part_surface(config, half_size)
    report = getattr(surface, "report", None)
    if report is None or report.source != "file" or config.resolution == "file":
        return []
    x0, x1, y0, y1 = surface.bounds
    if report.file_triangles <= 2 * math.ceil((x1 - x0) / 0.01) * math.ceil((y1 - y0) / 0.01):
        return []
    return [f"resolution: auto keeps the file's own {report.file_triangles} triangles (no "
            f"grid of 4-24 mm within R/25 and station.part.tolerance "
            f"{config.tolerance * 1e3:g} mm has fewer): the run goes at the file's pace; a "
            f"larger tolerance or a resolution in m resamples it"]


__all__ = ["PreparedPart", "part_deviation_mm", "part_warnings", "prepare_part"]
