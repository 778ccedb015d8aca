"""The tool's measured footprint kept for a raster's `spacing: auto`.

`drake-polish tif` measures the footprint of a scenario's tool (drake_polish.runs.tif: a
stroke at its force, law, part and tool motion) and the spacing of parallel passes that
sums it flattest. That measurement is kept in the cache (DRAKE_POLISH_CACHE/footprints,
default ~/.cache/drake_polish/footprints), under a key of everything the stroke's run
depends on: the station (its support on the table: keyframes aside), the controller, the
supervisor, the faults, the process (its dwell plan and target aside: the stroke runs at
the scenario's own press), the seed, the simulator, the path's speed, a part
file's contents and the stroke's own settings. A raster whose `reference.spacing` is "auto"
takes its spacing from there; `run`, `sweep` and `tif` measure it first where it is not
kept (drake_polish.runs.tif.measure_auto_spacing), anything else is refused with the
command that measures it.
"""

import dataclasses
import hashlib
import json
import os
from pathlib import Path
from typing import Optional

from drake_polish.errors import ConfigError

AUTO = "auto"
# The stroke `spacing: auto` is measured with (drake_polish.runs.tif.TifOptions' defaults:
# a 120 mm stroke, a 10 s spot, a 1 mm map where the process sets no grid).
DEFAULT_STROKE = {"length": 0.12, "dwell": 10.0, "grid": 0.001}
# What of a scenario's process the stroke leaves out: it runs at the scenario's own press (a
# dwell plan would vary it along the stroke), so its key leaves them out too.
STROKE_LEAVES_OUT = ("plan", "target")


def footprint_dir() -> Path:
    """DRAKE_POLISH_CACHE/footprints (default ~/.cache/drake_polish/footprints)."""
    return Path(os.environ.get("DRAKE_POLISH_CACHE",
                               Path.home() / ".cache" / "drake_polish")) / "footprints"


def footprint_key(scenario, stroke: Optional[dict] = None) -> str:
    """What identifies a scenario's measured footprint (see the module docstring)."""
    fields = dataclasses.asdict(scenario)
    for name in ("kind", "name", "description", "duration", "reference", "phases",
                 "recording_fps"):
        fields.pop(name, None)
    fields["station"]["plate_support"].pop("keyframes", None)  # the stroke's on its table
    if fields.get("process"):  # the stroke runs without a dwell plan (runs.tif.tif_scenarios)
        # None rather than removed: an unplanned scenario's key stays as it was.
        fields["process"].update(dict.fromkeys(STROKE_LEAVES_OUT))
    fields["speed"] = scenario.reference.speed
    fields["stroke"] = dict(DEFAULT_STROKE if stroke is None else stroke)
    part_file = scenario.station.part.file
    if part_file and Path(part_file).is_file():
        fields["part_sha"] = hashlib.sha256(Path(part_file).read_bytes()).hexdigest()
    text = json.dumps(fields, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def kept_footprint(scenario) -> Optional[dict]:
    """The kept measurement (tif.json's content) for this scenario, None if none."""
    file = footprint_dir() / f"{footprint_key(scenario)}.json"
    if not file.is_file():
        return None
    try:
        return json.loads(file.read_text())
    except (OSError, ValueError):
        return None  # a torn or foreign file: measured again


def keep_footprint(scenario, summary: dict, stroke: Optional[dict] = None) -> Optional[Path]:
    """Keeps a measurement (tif.json's content) with a spacing; returns the file, None when
    there is nothing to keep (the stroke did not complete) or the cache cannot be written
    (the measurement's own folder still holds it)."""
    if "spacing_mm" not in summary:
        return None
    folder = footprint_dir()
    file = folder / f"{footprint_key(scenario, stroke)}.json"
    temporary = file.with_suffix(f".{os.getpid()}.tmp")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        temporary.write_text(json.dumps(summary, indent=2) + "\n")
        os.replace(temporary, file)  # whole or not at all: a sweep's workers may race
    except OSError:
        return None
    return file


def auto_spacing(scenario, source: str = "") -> float:
    """The spacing (m) `spacing: auto` plans with: the kept footprint's flattest; a
    ConfigError that names the command to measure it when none is kept."""
    kept = kept_footprint(scenario)
    if kept is None:
        name = Path(source).name if source else "SCENARIO"
        raise ConfigError(f"is the spacing of the tool's measured footprint, and none is kept "
                          f"for this force, law, part and tool motion: `drake-polish tif "
                          f"{name}` measures it (run and sweep do so themselves)",
                          key="reference.spacing", value=AUTO)
    return float(kept["spacing_mm"]) * 1e-3


def with_auto_spacing(scenario, source: str = ""):
    """The scenario with a raster's `spacing: auto` replaced by the measured spacing (as it
    is otherwise)."""
    if scenario.reference.spacing != AUTO:
        return scenario
    spacing = auto_spacing(scenario, source)
    return dataclasses.replace(scenario, reference=dataclasses.replace(
        scenario.reference, spacing=spacing))
