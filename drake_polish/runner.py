"""Runs a polishing scenario and writes its results folder.

    DIR/metrics.json    metrics over the contact phase and per phase, status, timing
    DIR/log.npz         every logged signal at the control period (see diagram.LOGGED_SIGNALS)
    DIR/plots/*.png     constraints (Figs. 6, 8, 10), force, pose (Fig. 11), path (Fig. 12)
    DIR/recording.html  the run as a self-contained Meshcat recording (opens offline)
    DIR/diagram.dot     the diagram's graph (with --graphviz)

Results are written into a temporary folder next to DIR and renamed at the end. A run that
the supervisor or a solver failure (or Ctrl-C) ends early still writes everything up to
that point, with "status": "aborted" and the reason; a scenario that cannot even be built
leaves no folder.
"""

import contextlib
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
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_polish.diagram import MakePolishingDiagram
from drake_polish.metrics import compute_metrics
from drake_polish.plots import write_plots
from drake_polish.scenario import PolishingScenario, ScenarioError, validate_polishing_scenario
from drake_polish.systems.supervisor import ABORT_REASONS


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


@contextlib.contextmanager
def results_folder(out_dir: Path, force: bool):
    """A temporary folder beside out_dir, renamed to out_dir when the block ends.

    If the block fails, what it wrote is kept under out_dir (no result is lost); if it
    wrote nothing, the temporary folder is removed and out_dir is left as it was.
    """
    tmp_dir = prepare_output(out_dir, force)
    try:
        yield tmp_dir
    except BaseException:
        if any(tmp_dir.iterdir()):
            finish_output(tmp_dir, out_dir)
        else:
            shutil.rmtree(tmp_dir)
        raise
    finish_output(tmp_dir, out_dir)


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
    try:
        built = MakePolishingDiagram(scenario, meshcat)
    except (ValueError, RuntimeError) as e:  # a value validation could not foresee
        raise ScenarioError(f"{scenario.name}: cannot build the diagram: "
                            f"{str(e).splitlines()[0]}") from e
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.seed))
    status, reason = "completed", ""
    progress = _Progress(duration, progress_stream)
    if meshcat is not None:
        meshcat.StartRecording(frames_per_second=scenario.recording_fps,
                               set_visualizations_while_recording=False)
    wall0 = time.perf_counter()
    supervisor_context = built.supervisor.GetMyContextFromRoot(context)
    status_port = built.supervisor.GetOutputPort("status")
    t_abort = None
    try:
        simulator.Initialize()
        t_stop = duration
        while context.get_time() < t_stop - 1e-9:
            simulator.AdvanceTo(min(t_stop, context.get_time() + chunk))
            progress.update(context.get_time())
            supervisor_status = status_port.Eval(supervisor_context)
            if t_abort is None and supervisor_status[0] > 0:
                # Run on until the safe stop has ended, so that it is in the logs.
                t_abort = float(supervisor_status[2])
                t_stop = min(duration, t_abort + scenario.supervisor.stop_duration + 0.2)
                code = int(supervisor_status[1])
                status, reason = "aborted", f"supervisor: {ABORT_REASONS[code]}"
    except Exception as e:  # A solver failure ends the run; its results are kept.
        status = "aborted"
        reason = f"simulation error at t = {context.get_time():.3f} s: {e}"
        t_abort = context.get_time() if t_abort is None else t_abort
    except KeyboardInterrupt:  # Ctrl-C: stop, but write what was simulated.
        status = "aborted"
        reason = f"interrupted by the user at t = {context.get_time():.3f} s"
        t_abort = context.get_time() if t_abort is None else t_abort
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
    if t_abort is not None and reason.startswith("supervisor:"):
        reason += _abort_detail(log, times, t_abort, scenario)
    info = {
        "status": status,
        "reason": reason,
        "t_abort": t_abort,
        "t_end": float(context.get_time()),
        "wall_time_s": wall,
        "real_time_factor": float(context.get_time() / wall) if wall > 0 else None,
        "controller_tick_us_median": built.timer.median_us(),
        "X_W_base": built.X_W_base.GetAsMatrix4(),
        "diagram": built.diagram,
    }
    return times, log, info


def _abort_detail(log, times, t_abort, scenario) -> str:
    """The logged values behind a supervisor abort, for the reason line."""
    if times is None or times.size == 0:
        return ""
    k = int(np.clip(np.searchsorted(times, t_abort - 1e-9), 0, times.size - 1))
    F = log["wrench_seen"][:, k]
    code = int(log["supervisor_status"][1, min(k + 1, times.size - 1)])
    cfg = scenario.supervisor
    if code == 1:
        return (f" (smallest singular value {log['level1_min_singular_value'][0, k]:.4g} < "
                f"{cfg.min_singular_value:g})")
    if code == 2:
        return f" (F = [{F[0]:.2f}, {F[1]:.2f}, {F[2]:.2f}] N at t = {times[k]:.2f} s)"
    if code == 3:
        return f" (torques [{F[3]:.3f}, {F[4]:.3f}, {F[5]:.3f}] N·m at t = {times[k]:.2f} s)"
    if code in (4, 5):
        q = log["arm_state"][:, k]
        return f" (q = {np.round(q[:7], 3).tolist()}, q̇ = {np.round(q[7:], 3).tolist()})"
    if code == 6:
        return f" (|Fz| < {cfg.contact_force:g} N for more than {cfg.contact_lost_time:g} s)"
    if code == 8:
        return f" (the reading did not change for {cfg.stale_periods} periods)"
    if code == 10:
        error = np.abs(log["arm_state"][7:, k] - log["qdot_sent"][:, k])
        return (f" (|q̇ - q̇c| up to {error.max():.2f} rad/s for more than "
                f"{cfg.tracking_error_time:g} s)")
    return ""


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
    with results_folder(Path(out_dir), force) as tmp_dir:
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
            metrics["t_abort"] = info["t_abort"]
        if times is not None and times.size > 1:
            summary = compute_metrics(log, times, fz_ref, info["X_W_base"], scenario.phases,
                                      info["t_abort"])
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
    return metrics
