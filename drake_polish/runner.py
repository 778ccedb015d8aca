"""Runs a polishing scenario and writes its results folder.

    DIR/metrics.json    metrics over the contact phase and per phase, status, timing
    DIR/log.npz         every logged signal at the control period (see diagram.LOGGED_SIGNALS)
    DIR/plots/*.png     constraints (Figs. 6, 8, 10), force, pose (Fig. 11), path (Fig. 12)
    DIR/recording.html  the run as a self-contained Meshcat recording (opens offline)
    DIR/diagram.dot     the diagram's graph (with --graphviz)

Results are written into a temporary folder next to DIR and renamed at the end, so a
folder named DIR is always complete; a run that fails part-way still writes everything up
to that point, with "status": "aborted" and the reason.
"""

import dataclasses
import json
import math
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator

from drake_polish.diagram import MakePolishingDiagram
from drake_polish.metrics import compute_metrics
from drake_polish.plots import write_plots
from drake_polish.scenario import PolishingScenario, validate_polishing_scenario


class OutputExistsError(FileExistsError):
    """The output folder exists and --force was not given."""


def prepare_output(out_dir: Path, force: bool) -> Path:
    """A fresh temporary folder beside out_dir (out_dir itself must not exist unless force)."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not force:
        raise OutputExistsError(f"{out_dir}: the output folder exists; choose another with "
                                f"--out or pass --force to replace it")
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".tmp", dir=out_dir.parent))


def finish_output(tmp_dir: Path, out_dir: Path):
    """Moves the finished temporary folder to out_dir (replacing it if it exists)."""
    out_dir = Path(out_dir)
    if out_dir.exists():
        shutil.rmtree(out_dir)
    tmp_dir.rename(out_dir)


class _Progress:
    def __init__(self, duration, stream):
        self.duration, self.stream = duration, stream
        self.wall0 = time.perf_counter()

    def update(self, t, final=False):
        if self.stream is None:
            return
        wall = time.perf_counter() - self.wall0
        rtf = t / wall if wall > 0 else float("nan")
        width = 30
        filled = int(width * min(1.0, t / self.duration)) if self.duration > 0 else width
        self.stream.write(f"\r  [{'#' * filled}{'.' * (width - filled)}] "
                          f"{t:7.2f} / {self.duration:.2f} s  real-time factor {rtf:5.2f}")
        if final:
            self.stream.write("\n")
        self.stream.flush()


def _json_safe(value):
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (np.floating, np.integer)):
        return _json_safe(value.item())
    return value


def simulate_polishing(scenario: PolishingScenario, duration: Optional[float] = None,
                       meshcat=None, progress_stream=sys.stderr, chunk: float = 0.5):
    """Builds and simulates; returns (times, log dict, run info). Never raises mid-run."""
    duration = scenario.duration if duration is None else duration
    built = MakePolishingDiagram(scenario, meshcat)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.seed))
    status, reason = "completed", ""
    progress = _Progress(duration, progress_stream)
    if meshcat is not None:
        meshcat.StartRecording(frames_per_second=scenario.recording_fps,
                               set_visualizations_while_recording=False)
    wall0 = time.perf_counter()
    try:
        simulator.Initialize()
        t = 0.0
        while t < duration - 1e-9:
            t = min(duration, t + chunk)
            simulator.AdvanceTo(t)
            progress.update(context.get_time())
    except Exception as e:  # A solver failure ends the run; its results are kept.
        status, reason = "aborted", f"simulation error at t = {context.get_time():.3f} s: {e}"
    wall = time.perf_counter() - wall0
    progress.update(context.get_time(), final=True)
    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    times, log = None, {}
    for name, logger in built.loggers.items():
        data = logger.FindLog(context)
        log[name] = data.data().copy()
        times = data.sample_times().copy()
    info = {
        "status": status,
        "reason": reason,
        "t_end": float(context.get_time()),
        "wall_time_s": wall,
        "real_time_factor": float(context.get_time() / wall) if wall > 0 else None,
        "controller_tick_us_median": built.timer.median_us(),
        "X_W_base": built.X_W_base.GetAsMatrix4(),
        "diagram": built.diagram,
    }
    return times, log, info


def run_polishing_scenario(scenario: PolishingScenario, out_dir: Path,
                           duration: Optional[float] = None, recording: bool = True,
                           graphviz: bool = False, force: bool = False,
                           progress_stream=sys.stderr, source: str = ""):
    """Runs `scenario` and writes its results folder (see the module docstring).

    Returns the metrics dictionary written to metrics.json.
    """
    warnings = validate_polishing_scenario(scenario, source)
    for warning in warnings:
        print(f"warning: {warning}", file=sys.stderr)
    out_dir = Path(out_dir)
    tmp_dir = prepare_output(out_dir, force)
    try:
        meshcat = None
        if recording:
            from pydrake.geometry import Meshcat
            meshcat = Meshcat()
        times, log, info = simulate_polishing(scenario, duration, meshcat, progress_stream)
        fz_ref = scenario.controller.level1.fz_ref
        metrics = {
            "scenario": scenario.name,
            "source": source,
            "description": scenario.description,
            "seed": scenario.seed,
            "duration_s": duration if duration is not None else scenario.duration,
            "law": scenario.controller.switching_gain.law,
            "status": info["status"],
            "reason": info["reason"],
            "t_end": info["t_end"],
            "real_time_factor": info["real_time_factor"],
            "controller_tick_us_median": info["controller_tick_us_median"],
            "warnings": warnings,
        }
        if info["status"] == "aborted":
            metrics["t_abort"] = info["t_end"]
        if times is not None and times.size > 1:
            summary = compute_metrics(log, times, fz_ref, info["X_W_base"], scenario.phases)
            metrics["t_engaged"] = summary["t_engaged"]
            metrics.update(summary["contact_phase"])
            metrics["phases"] = summary["phases"]
            np.savez_compressed(tmp_dir / "log.npz", time=times, **log)
            write_plots(times, log, fz_ref, tmp_dir / "plots",
                        f"{scenario.name} ({scenario.controller.switching_gain.law})")
        (tmp_dir / "metrics.json").write_text(json.dumps(_json_safe(metrics), indent=2) + "\n")
        if meshcat is not None:
            (tmp_dir / "recording.html").write_text(meshcat.StaticHtml())
        if graphviz:
            (tmp_dir / "diagram.dot").write_text(info["diagram"].GetGraphvizString(max_depth=2))
    except BaseException:
        # Keep what was written so far under the final name: no result is lost.
        finish_output(tmp_dir, out_dir)
        raise
    finish_output(tmp_dir, out_dir)
    return metrics
