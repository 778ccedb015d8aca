"""Runs a scenario and writes its results folder: build, simulate, collect, write.

    DIR/metrics.json    metrics over the contact phase and per phase, status, timing
    DIR/log.npz         every logged signal at the control period (see diagram.py)
    DIR/plots/*.png     constraints (Figs. 6, 8, 10), force, pose (Fig. 11), path (Fig. 12)
    DIR/recording.html  the run as a self-contained Meshcat recording (opens offline)
    DIR/diagram.dot     the diagram's graph (with --graphviz)

Results are written into a temporary folder next to DIR and renamed at the end. A run's
status is "completed", "aborted" (the supervisor stopped the robot), "interrupted" (Ctrl-C)
or "failed" (the simulation raised); every one writes everything up to its end, and the
last two then raise again (KeyboardInterrupt, or the error). A scenario that cannot even
be built leaves no folder. Every scenario kind goes through `run_scenario`.
"""

import dataclasses
import json
import math
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.common.yaml import yaml_dump_typed
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_polish.part import part_deviation_mm
from drake_polish.cell import PLATE_MODEL
from drake_polish.controller import law_label
from drake_polish.diagram import MakePolishingDiagram, PolishingDiagram
from drake_polish.errors import ScenarioError
from drake_polish.dc_motor.study import run_dc_motor_scenario
from drake_polish.results.metrics import compute_metrics
from drake_polish.results.folders import results_folder
from drake_polish.views.pages import write_page_or_warn, write_run_page
from drake_polish.runs.abort import abort_detail
from drake_polish.runs.viewer import hold_viewer, live_meshcat, publish_recording
from drake_polish.runs.path_report import (engaged_time, path_metrics, path_phase,
                                                  plot_path_coverage, write_plan)
from drake_polish.results.progress import STDERR, ProgressLine, bar
from drake_polish.runs.removal_report import (color_part, plot_removal, region_of,
                                                     removal_map, removal_metrics,
                                                     write_removal)
from drake_polish.views.plots import write_run_plots
from drake_polish.scenario import LoadedScenario, prepare_scenario, scenario_from_data
from drake_polish.scenario import (PhaseConfig, PolishingScenario, PreparedScenario,
                                   check_polishing_scenario, prepare_polishing_scenario)
from drake_polish.systems.supervisor import AbortReason, SupervisorStatus
from drake_polish.systems.timing import profile_diagram

__all__ = ["RunOptions", "SimulationResult", "run_scenario", "run_scenario_data",
           "run_polishing_scenario", "polishing_metrics", "build_polishing",
           "simulate_polishing"]


@dataclasses.dataclass
class RunOptions:
    """How to run a scenario (what the `run` command's flags set).

    Attributes:
        duration: simulated seconds (None: the scenario's).
        recording: write recording.html (a Meshcat recording).
        graphviz: write diagram.dot.
        force: replace an existing results folder.
        progress_stream: where the progress bar goes (None: nowhere; STDERR: sys.stderr,
            drawn only on a terminal).
        plots: write plots/ (a sweep leaves them out: its own plots compare the runs).
        meshcat: serve a live Meshcat while the run goes (its URL printed to the progress
            stream), paced at realtime_rate; the recording is written as well.
        realtime_rate: with meshcat, the pace (1 = real time, 0 = as fast as it goes).
        hold_viewer: with meshcat, keep serving the finished run until Ctrl-C.
    """
    duration: Optional[float] = None
    recording: bool = True
    graphviz: bool = False
    force: bool = False
    progress_stream: object = STDERR
    plots: bool = True
    meshcat: bool = False
    realtime_rate: float = 1.0
    hold_viewer: bool = False


@dataclasses.dataclass
class SimulationResult:
    """What one simulated polishing run produced.

    Attributes:
        times: the log's sample times (s).
        log: every logged signal (rows x samples), by log name.
        status: "completed", "aborted", "interrupted" or "failed".
        reason: why it did not complete ("" if it did).
        t_abort: when it stopped polishing (s; None if it completed).
        t_end: the last simulated time (s).
        wall_time_s, real_time_factor: the simulation's wall time and t_end / wall time.
        cpu_time_s: the simulation's CPU time (this process'; what other processes on the
            machine take from it does not count, as it does in the wall time).
        controller_tick_us_median: median wall time of one control update of all control
            systems together (µs).
        X_W_base: the arm base's pose in the world (4x4).
        diagram: the simulated Diagram (for its graph).
        error: the exception that ended a "failed" or "interrupted" run.
        removal: {"volumes" [ny, nx] (m³), "grid" (RemovalGrid), "totals"} of a run with a
            process, else None.
        X_W_part: the part's pose in the world at the end (4x4).
    """
    times: np.ndarray
    log: Dict[str, np.ndarray]
    status: str
    reason: str
    t_abort: Optional[float]
    t_end: float
    wall_time_s: float
    real_time_factor: Optional[float]
    controller_tick_us_median: float
    X_W_base: np.ndarray
    diagram: object = None
    error: Optional[BaseException] = None
    removal: Optional[dict] = None
    X_W_part: Optional[np.ndarray] = None
    cpu_time_s: Optional[float] = None


def _progress(duration: float, stream) -> ProgressLine:
    def render(t, wall):
        rtf = t / wall if wall > 0 else float("nan")
        fraction = t / duration if duration > 0 else 1.0
        return (f"  {bar(fraction)} {t:7.2f} / {duration:.2f} s  real-time factor "
                f"{rtf:5.2f}")
    return ProgressLine(render, stream)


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


# ---------------------------------------------------------------------------------------
# Build, simulate, collect.

def build_polishing(scenario: PolishingScenario, meshcat=None,
                    prepared: Optional[PreparedScenario] = None) -> PolishingDiagram:
    """The scenario's diagram; a value its checks could not foresee is a ScenarioError."""
    if prepared is None:
        prepared = prepare_polishing_scenario(scenario, scenario.name)
    try:
        return MakePolishingDiagram(scenario, meshcat, prepared)
    except ScenarioError:
        raise
    except (ValueError, RuntimeError) as e:
        raise ScenarioError(f"cannot build the diagram: {str(e).splitlines()[0]}",
                            file=scenario.name) from e


@dataclasses.dataclass
class _Outcome:
    status: str = "completed"
    reason: str = ""
    t_abort: Optional[float] = None
    error: Optional[BaseException] = None


def path_end_of(built, context, hold):
    """A function giving when a run with reference.hold_at_end = hold ends (inf until the
    tool has engaged), or None: the run lasts its duration."""
    if hold is None:
        return None
    reference = built.controller.GetSubsystemByName("reference_path")
    reference_context = reference.GetMyContextFromRoot(context)

    def end():
        t = reference.path_end_time(reference_context) + hold
        return t if np.isfinite(t) else np.inf
    return end


def _advance(simulator, built, scenario, duration, progress, chunk,
             on_chunk=None) -> _Outcome:
    """Runs the simulator to `duration`, or on through the safe stop after an abort; a
    planned path's run with reference.hold_at_end set ends that long after its path."""
    context = simulator.get_mutable_context()
    supervisor = built.supervisor
    supervisor_context = supervisor.GetMyContextFromRoot(context)
    status_port = supervisor.GetOutputPort("status")
    outcome = _Outcome()
    path_end = path_end_of(built, context, scenario.reference.hold_at_end)
    try:
        simulator.Initialize()
        t_stop = duration
        while context.get_time() < t_stop - 1e-9:
            if path_end is not None and outcome.t_abort is None:
                # Before the chunk, so that the run ends on the path's end and its hold
                # (known once the tool has engaged, in an earlier chunk).
                t_stop = min(t_stop, path_end())
                if context.get_time() >= t_stop - 1e-9:
                    break
            simulator.AdvanceTo(min(t_stop, context.get_time() + chunk))
            progress.update(context.get_time())
            if on_chunk is not None:
                on_chunk(context.get_time())
            status = SupervisorStatus(status_port.Eval(supervisor_context))
            if outcome.t_abort is None and status.aborted:
                # Run on until the safe stop has ended, so that it is in the logs.
                outcome.t_abort = float(status.t_abort)
                t_stop = min(duration, outcome.t_abort + scenario.supervisor.stop_duration + 0.2)
                outcome.status = "aborted"
                outcome.reason = f"supervisor: {AbortReason(int(status.reason)).message}"
    except KeyboardInterrupt as e:  # Ctrl-C: stop, but keep what was simulated.
        outcome.status, outcome.error = "interrupted", e
        by = f"by {e.args[0]}" if e.args else "by the user"  # SIGTERM (cli), else Ctrl-C
        outcome.reason = f"interrupted {by} at t = {context.get_time():.3f} s"
    except Exception as e:  # noqa: BLE001 -- kept in the results, then raised again
        outcome.status, outcome.error = "failed", e
        outcome.reason = (f"simulation error at t = {context.get_time():.3f} s: "
                          f"{str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__}")
    if outcome.error is not None and outcome.t_abort is None:
        outcome.t_abort = context.get_time()
    elif (path_end is not None and outcome.status == "completed"
          and context.get_time() < duration - 1e-9):
        hold = scenario.reference.hold_at_end
        outcome.reason = (f"the path ended at {path_end() - hold:.2f} s and the run "
                          f"{hold:g} s after it (reference.hold_at_end), before the duration")
    return outcome


def scenario_simulator(diagram, scenario, realtime_rate: float = 0.0) -> Simulator:
    """A Simulator of `diagram` as the scenario sets it (its `simulator:` config, its
    context randomised from its seed), at the target pace realtime_rate (0: as fast as it
    goes); not yet initialised."""
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    diagram.SetRandomContext(simulator.get_mutable_context(), RandomGenerator(scenario.seed))
    simulator.set_target_realtime_rate(realtime_rate)
    return simulator


def simulate_polishing(scenario: PolishingScenario, duration: Optional[float] = None,
                       meshcat=None, progress_stream=STDERR,
                       chunk: float = 0.5, live: bool = False,
                       realtime_rate: float = 0.0,
                       prepared: Optional[PreparedScenario] = None,
                       on_chunk=None) -> SimulationResult:
    """Builds and simulates `scenario`; returns what it produced. Raises only for a scenario
    that cannot be built (a failed or interrupted simulation is a result, with its error).

    live: the meshcat shows the run as it goes (else it only records it, which is cheaper);
    realtime_rate: the simulator's target pace (0: as fast as it goes); prepared: the
    scenario prepared (prepare_polishing_scenario), done here if not given; on_chunk: called
    with the simulated time after every chunk (the bench's pace)."""
    duration = scenario.duration if duration is None else duration
    built = build_polishing(scenario, meshcat, prepared)
    simulator = scenario_simulator(built.diagram, scenario, realtime_rate)
    context = simulator.get_mutable_context()
    progress = _progress(duration, progress_stream)
    if meshcat is not None:
        meshcat.StartRecording(frames_per_second=scenario.recording_fps,
                               set_visualizations_while_recording=live)
    timer = profile_diagram(built.diagram, scenario.controller.period, tick=built.controller)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    with timer.attached():
        outcome = _advance(simulator, built, scenario, duration, progress, chunk, on_chunk)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    progress.finish(context.get_time())
    if meshcat is not None:
        publish_recording(meshcat)
    return _collect(built, context, scenario, outcome, wall, timer, cpu)


def _collect(built, context, scenario, outcome: _Outcome, wall, timer,
             cpu) -> SimulationResult:
    times, log = np.zeros(0), {}
    for name, logger in built.loggers.items():
        data = logger.FindLog(context)
        log[name] = data.data().copy()
        times = data.sample_times().copy()
    # A run that raised during a publish may have logged some signals of its last sample
    # and not others: keep the samples every signal has.
    n = min([times.size] + [values.shape[1] for values in log.values()])
    times = times[:n]
    log = {name: values[:, :n] for name, values in log.items()}
    reason = outcome.reason
    if outcome.status == "aborted":
        reason += abort_detail(log, times, outcome.t_abort, scenario)
    t_end = float(context.get_time())
    removal = None
    if built.removal is not None:
        removal_context = built.removal.GetMyContextFromRoot(context)
        removal = {"volumes": built.removal.volumes(removal_context),
                   "grid": built.removal.grid, "totals": built.removal.totals(removal_context)}
    plant = built.station.GetSubsystemByName("plant")
    plant_context = plant.GetMyContextFromRoot(context)
    X_W_part = plant.GetBodyByName(PLATE_MODEL).EvalPoseInWorld(plant_context).GetAsMatrix4()
    return SimulationResult(
        times=times, log=log, status=outcome.status, reason=reason, t_abort=outcome.t_abort,
        t_end=t_end, wall_time_s=wall, real_time_factor=t_end / wall if wall > 0 else None,
        controller_tick_us_median=timer.tick_us_median(), X_W_base=built.X_W_base.GetAsMatrix4(),
        diagram=built.diagram, error=outcome.error, removal=removal, X_W_part=X_W_part,
        cpu_time_s=cpu)


# ---------------------------------------------------------------------------------------
# Write: one pipeline for every scenario kind.

def run_scenario(loaded: LoadedScenario, out_dir: Path,
                 options: RunOptions = RunOptions()) -> dict:
    """Runs a checked scenario of any kind and writes its results folder.

    Returns the metrics dictionary written to metrics.json.
    """
    for warning in loaded.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    # The part and the start before the results folder: bad geometry writes nothing.
    loaded = prepare_scenario(loaded)
    viewer = []
    with results_folder(Path(out_dir), options.force) as tmp_dir:
        # The scenario as it runs (every default filled in), first: whatever ends the run
        # (Ctrl-C, a crash, SIGTERM), its folder says what was run.
        (tmp_dir / "scenario.yaml").write_text(yaml_dump_typed(loaded.scenario))
        if loaded.kind == "dc_motor":
            metrics = run_dc_motor_scenario(loaded.scenario, tmp_dir)
            write_page_or_warn(write_run_page, tmp_dir)
            return metrics
        metrics = _run_polishing(loaded, tmp_dir, options, viewer)
    if viewer and options.hold_viewer:
        hold_viewer(viewer[0])
    return metrics


def run_scenario_data(data: dict, source: str, out_dir: Path,
                      options: RunOptions = RunOptions()) -> dict:
    """run_scenario of scenario data (plain YAML data, as a file or a sweep gives it): what
    a worker process is sent, since Drake's config structs do not pickle."""
    return run_scenario(scenario_from_data(data, source), out_dir, options)


def _run_polishing(loaded: LoadedScenario, tmp_dir: Path, options: RunOptions,
                   viewer: list) -> dict:
    scenario = loaded.scenario
    meshcat = None
    if options.recording or options.meshcat:
        meshcat = live_meshcat()
        if options.meshcat:
            viewer.append(meshcat)
            print(f"Meshcat: {meshcat.web_url()} (live, paced at "
                  f"{options.realtime_rate:g}x real time)", file=sys.stderr, flush=True)
    result = simulate_polishing(scenario, options.duration, meshcat, options.progress_stream,
                                live=options.meshcat,
                                realtime_rate=options.realtime_rate if options.meshcat else 0.0,
                                prepared=loaded.prepared)
    plan = loaded.prepared.path if loaded.prepared is not None else None
    # The data first (the log, the plan, the removal map, the metrics), then the views of it
    # (figures, the part's colours, the recording), each of which may fail without losing
    # the run: a view that cannot be drawn is a warning in metrics.json and on stderr.
    if result.times.size > 1:
        np.savez_compressed(tmp_dir / "log.npz", time=result.times, **result.log)
    if plan is not None:
        write_plan(plan, tmp_dir)
    metrics = polishing_metrics(scenario, result, loaded.source, loaded.warnings,
                                options.duration, plan)
    removal = None
    if result.removal is not None:
        removal = removal_map(result.removal["volumes"], result.removal["grid"],
                              region_of(scenario.process, result.removal["grid"], plan,
                                        scenario.station.surface()),
                              scenario.process.preston_coefficient)
        metrics["removal"] = removal_metrics(removal, result.removal["totals"])
        write_removal(tmp_dir, removal)
    _write_metrics(tmp_dir, metrics)
    title = f"{scenario.name} ({law_label(scenario.controller)})"
    views = []
    if options.plots and result.times.size > 1:
        phases = [p for p in metrics.get("phases", []) if not p.get("too_short")]
        views.append(("plots/", lambda: write_run_plots(
            result.times, result.log, scenario.controller.level1.fz_ref, tmp_dir / "plots",
            title, scenario.controller.force_law == "sliding_mode",
            phases=[PhaseConfig(p["name"], p["t0"], p["t1"]) for p in phases])))
        if plan is not None:  # the plan and the contact trace over the part
            views.append(("plots/path.png", lambda: plot_path_coverage(
                plan, tmp_dir / "plots" / "path.png", title, result.log, result.times,
                result.X_W_base, result.t_abort)))
    if removal is not None:
        if options.plots:
            views.append(("plots/removal.png", lambda: plot_removal(
                removal, tmp_dir / "plots" / "removal.png", title, plan, metrics["removal"],
                scenario.reference.angle_deg)))
        if meshcat is not None:
            views.append(("the recording's part colours", lambda: color_part(
                meshcat, removal, result.X_W_part, scenario.station.surface())))
    if meshcat is not None and options.recording:
        views.append(("recording.html", lambda: (tmp_dir / "recording.html").write_text(
            meshcat.StaticHtml())))
    if options.graphviz:
        views.append(("diagram.dot", lambda: (tmp_dir / "diagram.dot").write_text(
            result.diagram.GetGraphvizString(max_depth=2))))
    failed = []
    for what, draw in views:
        try:
            draw()
        except Exception as e:  # noqa: BLE001 -- a view of the results, not the results
            failed.append(f"{what} was not written ({type(e).__name__}: {e})")
            print(f"warning: {failed[-1]}", file=sys.stderr)
    if failed:
        metrics["warnings"] = list(metrics.get("warnings", [])) + failed
        _write_metrics(tmp_dir, metrics)
    write_page_or_warn(write_run_page, tmp_dir)  # index.html: the run on one page
    if result.error is not None:
        raise result.error
    return metrics


def _write_metrics(folder: Path, metrics: dict):
    (folder / "metrics.json").write_text(json.dumps(_json_safe(metrics), indent=2) + "\n")


def polishing_metrics(scenario: PolishingScenario, result: SimulationResult, source: str = "",
                      warnings: List[str] = (), duration: Optional[float] = None,
                      plan=None) -> dict:
    """The contents of metrics.json for one polishing run (plan: its planned path, whose
    phase "path" and path metrics it then has)."""
    metrics = {
        "scenario": scenario.name,
        "source": source,
        "description": scenario.description,
        "seed": scenario.seed,
        "duration_s": duration if duration is not None else scenario.duration,
        "law": law_label(scenario.controller),
        "force_law": scenario.controller.force_law,
        "status": result.status,
        "reason": result.reason,
        "t_end": result.t_end,
        "real_time_factor": result.real_time_factor,
        "controller_tick_us_median": result.controller_tick_us_median,
        "warnings": list(warnings),
    }
    deviation = part_deviation_mm(scenario.station.surface())
    if deviation is not None:  # a user's file: how far the simulated surface is from it
        metrics["part_deviation_mm"] = deviation
    if result.status != "completed":
        metrics["t_abort"] = result.t_abort
    if result.times.size > 1:
        phases = list(scenario.phases)
        if plan is not None and not any(p.name == "path" for p in phases):
            phase = path_phase(plan, engaged_time(result.log, result.times))
            phases += [phase] if phase is not None else []
        summary = compute_metrics(result.log, result.times, scenario.controller.level1.fz_ref,
                                  result.X_W_base, phases, result.t_abort,
                                  scenario.controller.force_law == "sliding_mode",
                                  scenario.station.surface())
        metrics["t_engaged"] = summary["t_engaged"]
        metrics["reengagements"] = summary["reengagements"]
        metrics["reengagement_times"] = summary["reengagement_times"]
        metrics.update(summary["contact_phase"])
        metrics["phases"] = summary["phases"]
        metrics["warnings"] = metrics["warnings"] + summary["warnings"]
        if plan is not None:
            metrics.update(path_metrics(plan, result.log, result.times, result.X_W_base,
                                        result.t_end, result.t_abort if result.status
                                        != "completed" else None))
    return metrics


def run_polishing_scenario(scenario: PolishingScenario, out_dir: Path,
                           duration: Optional[float] = None, recording: bool = True,
                           graphviz: bool = False, force: bool = False,
                           progress_stream=STDERR, source: str = ""):
    """Checks and runs a polishing scenario and writes its results folder (see the module
    docstring). Returns the metrics dictionary written to metrics.json."""
    loaded = LoadedScenario("polishing", scenario, source,
                            check_polishing_scenario(scenario, source))
    return run_scenario(loaded, out_dir, RunOptions(duration, recording, graphviz, force,
                                                    progress_stream))
