"""`drake-polish tif`: the tool's footprint measured in simulation, at a scenario's force,
law, part and tool motion.

Two runs of the scenario, into DIR/stroke/ and DIR/spot/ (run folders, as `run` writes):

* a straight stroke along the part's x from the tool's start (the part's apex) over
  `length` at the scenario's path speed: its removal map across the pass's steady middle is
  the profile a raster's passes sum (core.tif), and its rate the removal per minute;
* a spot (the tool pressed at its start for `dwell` seconds): the 2-D footprint of a pad
  that moves on its own (rotary or orbital). A pad that only translates removes nothing
  standing still (Preston's law needs sliding): then the spot is not run and the footprint
  is the stroke's map.

Both keep the scenario's controller, station and process (its tool motion, its k_p) but
not its reference, phases or support keyframes (a lifted plate is not the footprint), nor
its dwell plan and target (the stroke runs at the scenario's own press). From
them: DIR/tif.json (the profile, its width, the removal rate, the flattest spacing and its
ripple, and the curve it was chosen from), DIR/tif.npz (the footprint map, part frame) and
DIR/plots/tif.png. The measurement is kept in the cache (scenario.footprint), where a
raster's `spacing: auto` finds it; measure_auto_spacing measures it for a scenario that
asks for it and has none kept.
"""

import dataclasses
import json
import math
from pathlib import Path
from typing import Optional

import numpy as np

from drake_polish.config_io import merge
from drake_polish.core.tif import flattest_spacing, stroke_profile
from drake_polish.errors import ScenarioError, UsageError
from drake_polish.results.folders import results_folder
from drake_polish.runs.batch import run_batch
from drake_polish.runs.run import RunOptions
from drake_polish.scenario import prepare_scenario, scenario_from_data
from drake_polish.scenario.footprint import (AUTO, STROKE_LEAVES_OUT, footprint_dir,
                                             footprint_key, keep_footprint, kept_footprint)
from drake_polish.views.tif_plot import plot_tif

# Time the tool takes to approach, press and settle before a path starts (s, generous: the
# shipped scenarios engage within 2-6 s).
ENGAGEMENT_TIME = 8.0
# The stretch of the stroke its profile is averaged over: clear of the start (engagement,
# the speed's rise) and of the end (its fall).
STEADY = (0.3, 0.8)


@dataclasses.dataclass
class TifOptions:
    """How the footprint is measured (the `tif` command's flags).

    Attributes:
        length (m): the stroke's length along the part's x.
        dwell (s): the spot's time pressed in place (rotary or orbital pads only).
        grid (m): the removal map's cell, where the scenario's process sets none.
        force: replace an earlier tif folder.
        jobs: runs at once (the stroke and the spot).
    """
    length: float = 0.12
    dwell: float = 10.0
    grid: float = 0.001
    force: bool = False
    jobs: int = 2


def tif_scenarios(data: dict, source: str, stroke_file: Path, options: TifOptions) -> dict:
    """{"stroke": data, "spot": data or None}: the two runs' scenario data: the scenario's
    station, controller and process at its own press, without a dwell plan (it would vary
    the press along the stroke) or the target it plans for."""
    process = {k: v for k, v in (data.get("process") or {}).items()
               if k not in STROKE_LEAVES_OUT}
    process.setdefault("grid", options.grid)
    reference = data.get("reference") or {}
    speed = float(reference.get("speed", 0.02))
    base = {k: v for k, v in data.items() if k not in ("reference", "phases", "process")}
    support = dict((base.get("station") or {}).get("plate_support") or {})
    support["keyframes"] = [{"time": 0.0}]  # on its table throughout
    base = merge(base, {"station": {"plate_support": support}, "process": process})
    stroke = dict(base, name=f"{data.get('name', 'tif')}_stroke", reference={
        "shape": "waypoints", "file": str(stroke_file), "speed": speed},
        duration=ENGAGEMENT_TIME + options.length / speed + 3.0)
    motion = (process.get("tool_motion") or {}).get("kind", "none")
    spot = None
    if motion != "none":
        spot = dict(base, name=f"{data.get('name', 'tif')}_spot",
                    reference={"shape": "point"}, duration=ENGAGEMENT_TIME + options.dwell)
    return {"stroke": stroke, "spot": spot}


def run_tif(data: dict, source: str, out_dir: Path, options: TifOptions = TifOptions()) -> dict:
    """Measures the footprint; returns tif.json's content."""
    if not (0.02 <= options.length <= 0.3):
        raise UsageError(f"{options.length} must lie in [0.02, 0.3] m", key="--length",
                         value=options.length)
    if not (0 < options.dwell < math.inf):
        raise UsageError(f"{options.dwell} must be a finite number > 0 s", key="--dwell",
                         value=options.dwell)
    with results_folder(Path(out_dir), options.force, kind="tif") as tmp:
        stroke_file = tmp / "stroke.csv"
        stroke_file.write_text(f"x, y\n0.0, 0.0\n{options.length:.6f}, 0.0\n")
        runs = {name: d for name, d in tif_scenarios(data, source, stroke_file,
                                                      options).items() if d is not None}
        # Checked and prepared (the part, the start, the stroke on the part) before either
        # runs: a stroke off the part is refused here, and leaves no folder.
        try:
            loaded = [prepare_scenario(scenario_from_data(d, f"{source} [{name}]"))
                      for name, d in runs.items()]
        except BaseException:
            stroke_file.unlink()
            raise
        paths = [tmp / f"{name}.yaml" for name in runs]
        results = run_batch(paths, loaded, [tmp / name for name in runs],
                            RunOptions(recording=False), min(options.jobs, len(runs)))
        for name in runs:  # the stroke's file as it is named once the folder is in place
            recorded = tmp / name / "scenario.yaml"
            if recorded.is_file():
                recorded.write_text(recorded.read_text().replace(
                    str(stroke_file), str(Path(out_dir).resolve() / "stroke.csv")))
        summary = tif_summary(tmp, data, options, {n: m for n, (m, _) in results.items()})
        _write_footprint(tmp, summary)
        (tmp / "tif.json").write_text(json.dumps(summary, indent=2) + "\n")
        if "profile" in summary:
            plot_tif(tmp / "plots" / "tif.png", summary, tmp / "tif.npz")
    keep_footprint(scenario_from_data(data, source).scenario, summary,
                   {"length": options.length, "dwell": options.dwell, "grid": options.grid})
    return summary


def measure_auto_spacing(loaded, jobs: int = 2):
    """Measures the footprint of a scenario whose raster asks for `spacing: auto` and has
    none kept (its runs in the cache's footprints/runs/<key>/, as `tif` writes them); the
    scenario as it was. ScenarioError when the stroke does not complete."""
    if (loaded.kind != "polishing" or loaded.scenario.reference.spacing != AUTO
            or kept_footprint(loaded.scenario) is not None):
        return loaded
    if loaded.data is None:
        raise ScenarioError("needs the scenario's data to measure the footprint",
                            file=loaded.source, key="reference.spacing", value=AUTO)
    out = footprint_dir() / "runs" / footprint_key(loaded.scenario)
    name = Path(loaded.source).name or loaded.scenario.name
    print(f"{name}: spacing auto: measuring the tool's footprint (a stroke, as `drake-polish "
          f"tif` runs it) -> {out}", flush=True)
    summary = run_tif(loaded.data, loaded.source, out, TifOptions(force=True, jobs=jobs))
    if "spacing_mm" not in summary:
        raise ScenarioError(f"is the measured footprint's, and its stroke did not give one: "
                            f"{summary.get('reason', '')} (see {out})", file=loaded.source,
                            key="reference.spacing", value=AUTO)
    if kept_footprint(loaded.scenario) is None:
        raise ScenarioError(f"is the measured footprint's, and the cache {footprint_dir()} "
                            f"cannot keep it (set DRAKE_POLISH_CACHE); the measurement is in "
                            f"{out}", file=loaded.source, key="reference.spacing", value=AUTO)
    print(f"{name}: spacing auto: {summary['spacing_mm']:.1f} mm (ripple "
          f"{summary['ripple_pct']:.1f} %)", flush=True)
    return loaded


def tif_summary(folder: Path, data: dict, options: TifOptions, metrics: dict) -> dict:
    """tif.json's content from the runs' folders (stroke/, spot/) and metrics."""
    stroke = metrics["stroke"]
    summary = {"scenario": data.get("name", ""), "status": {n: m.get("status")
                                                           for n, m in metrics.items()},
               "force_N": abs(float(((data.get("controller") or {}).get("level1") or {})
                                    .get("fz_ref", -15.0))),
               "length_m": options.length,
               "tool_motion": ((data.get("process") or {}).get("tool_motion") or {})
               .get("kind", "none")}
    if stroke.get("status") != "completed" or not (folder / "stroke" / "removal.npz").is_file():
        summary["reason"] = f"the stroke did not complete: {stroke.get('reason', '')}"
        return summary
    removal = np.load(folder / "stroke" / "removal.npz")
    x0, x1 = (STEADY[0] * options.length, STEADY[1] * options.length)
    profile = stroke_profile(removal["depth_m"], removal["x_m"], removal["y_m"], (x0, x1))
    choice = flattest_spacing(profile)
    summary.update({
        "removal_rate_mm3_per_min": stroke["removal"]["rate_mm3_per_min"],
        "preston_coefficient_m2_per_N": float(removal["preston_coefficient_m2_per_N"]),
        "profile": {"offset_mm": (profile.offsets_m * 1e3).round(4).tolist(),
                    "depth_um": (profile.depth_m * 1e6).tolist(),
                    "averaged_over_x_mm": [x0 * 1e3, x1 * 1e3]},
        "footprint_width_mm": round(profile.width_m() * 1e3, 4),
        "pass_volume_mm3_per_m": profile.area_m2 * 1e9,
        "spacing_mm": round(choice.spacing_m * 1e3, 4),
        "ripple_pct": choice.ripple * 100,
        "mean_depth_per_pass_um": choice.mean_depth_m * 1e6,
        "spacing_candidates": [{"spacing_mm": round(s * 1e3, 4), "ripple_pct": r * 100}
                               for s, r in choice.candidates]})
    return summary


def _write_footprint(folder: Path, summary: dict):
    """tif.npz: the spot's map (a moving pad), else the stroke's, with which it is."""
    kind = "spot" if (folder / "spot" / "removal.npz").is_file() else "stroke"
    source = folder / kind / "removal.npz"
    if not source.is_file():
        return
    removal = np.load(source)
    np.savez_compressed(folder / "tif.npz", depth_m=removal["depth_m"], x_m=removal["x_m"],
                        y_m=removal["y_m"], kind=np.array(kind))
    summary["footprint_map"] = kind


def tif_target(out: Optional[str], name: str) -> Path:
    return Path(out) if out else Path("results") / f"{name}_tif"
