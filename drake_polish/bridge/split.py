"""`drake-polish run SCENARIO --split` and `drake-polish station`: the two processes, and
the results folder of a split run.

run --split starts the station (`python -m drake_polish.cli station ... --serve
127.0.0.1:0`, which prints the port it got) and then the controller (`python -m
drake_polish.bridge.controller_side ... --station 127.0.0.1:PORT`, no simulator module
loaded), waits for both, and writes the folder a simulated run writes (metrics.json,
log.npz, plots/, scenario.yaml) plus bridge.json, through results.folders.results_folder.

The log is the station's: its own signals sampled at the control period as in one process
(arm_state, support_state, wrench_raw, truth), what it applied (qdot_applied) and its
watchdog's status (bridge_status), and the controller's logged outputs as the controller
sent them for each tick (POLISH_CONTROLLER_LOG), placed at their tick's time under the log
names of a simulated run (diagram.CONTROLLER_SIGNALS). A tick whose message never came
holds the one before (counted in bridge.json). The supervisor_status is the controller's,
or the station's watchdog's once it latched first.
"""

import dataclasses
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import List, Optional, Tuple

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

import drake_polish
from drake_polish.bridge.args import DEFAULT_MAX_LATE
from drake_polish.bridge.inject import parse_faults
from drake_polish.bridge.station_side import StationOptions, StationOutcome, run_station
from drake_polish.controller import law_label
from drake_polish.diagram import CONTROLLER_SIGNALS
from drake_polish.errors import (EXIT_COMPLETED, EXIT_CRASHED, EXIT_STOPPED, DrakePolishError,
                                 ScenarioError, UsageError)
from drake_polish.results.folders import results_folder
from drake_polish.views.pages import write_page_or_warn, write_run_page
from drake_polish.views.plots import write_run_plots
from drake_polish.runs.abort import abort_detail
from drake_polish.runs.run import (SimulationResult, _json_safe,
                                          polishing_metrics)
from drake_polish.config_io import resolve_shipped
from drake_polish.scenario import LoadedScenario, load_scenario, prepare_scenario
from drake_polish.scenario import PhaseConfig
from drake_polish.systems.supervisor import AbortReason, SupervisorStatus

BRIDGE_REASONS = (AbortReason.COMMAND_TIMEOUT, AbortReason.STALE_INPUT, AbortReason.OVERRUN)
TRANSPORT = ("UDP unicast, one datagram per LCM message (header: channel, sequence number, "
             "send time), between DrakeLcm('memq://') buses")


def check_split_scenario(loaded: LoadedScenario):
    """What a split run cannot do, refused in one line before anything starts."""
    scenario = loaded.scenario
    if loaded.kind != "polishing":
        raise ScenarioError("a split run is a polishing scenario's (station and controller)",
                            file=loaded.source, key="kind", value=loaded.kind)
    if scenario.reference.planned:
        raise ScenarioError(f"shape {scenario.reference.shape} is planned over the part: the "
                            f"controller process runs the circle and the point only",
                            file=loaded.source, key="reference.shape",
                            value=scenario.reference.shape)
    if scenario.process is not None:
        # The removal map is the one-process diagram's; the station process builds none.
        raise ScenarioError("a split run writes no removal map: run this scenario in one "
                            "process (without --split)", file=loaded.source, key="process")


# ---------------------------------------------------------------------------------------
# The station command.

def _check_duration(duration):
    if duration is not None and not (duration > 0 and math.isfinite(duration)):
        raise UsageError(f"{duration} must be a finite number > 0 s", key="--duration",
                         value=duration)


def station_main(args) -> int:
    """The `station` command."""
    _check_duration(args.duration)
    parse_faults(args.inject)
    from drake_polish.bridge.wire import parse_address
    try:
        parse_address(args.serve)
    except ValueError as e:
        raise UsageError(str(e), key="--serve", value=args.serve) from e
    if args.out:
        from drake_polish.results.folders import check_target
        check_target(Path(args.out), "run", args.force)
    loaded = prepare_scenario(load_scenario(resolve_shipped(args.scenario, "scenario")))
    check_split_scenario(loaded)
    for warning in loaded.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    start = time.monotonic()
    try:
        outcome = run_station(loaded.scenario, loaded.prepared, StationOptions(
            serve=args.serve, duration=args.duration, inject=list(args.inject),
            wait=args.wait))
    except TimeoutError as e:
        raise UsageError(str(e), key="--wait", value=args.wait) from e
    if args.log:
        outcome.save(args.log)
    if args.out:
        with results_folder(Path(args.out), args.force) as tmp:
            metrics = write_split_results(tmp, loaded, outcome, None, args.duration,
                                          time.monotonic() - start)
        status, reason = metrics["status"], metrics.get("reason", "")
    else:
        status, reason = station_status(loaded, outcome)
    print(f"station: {status}" + (f" ({reason})" if reason else "")
          + f"; ended by {outcome.report['ended_by']} at t = {outcome.report['t_end']:.2f} s",
          file=sys.stderr)
    return station_exit_status(status, outcome.report)


def station_status(loaded: LoadedScenario, outcome: StationOutcome) -> Tuple[str, str]:
    """(status, reason) of the station's run, as its results folder would say: the merged
    log's (the controller's supervisor, either side's watchdog)."""
    if outcome.controller_times.size == 0:
        return "failed", "the controller process ended before it logged anything"
    times, log, _ = merge_logs(outcome)
    status, reason, _ = _outcome_of(times, log, loaded.scenario)
    return status, _named_late_side(reason, log, outcome.report.get("controller_bye"))


def station_exit_status(status: str, report: dict) -> int:
    """The station command's exit status: completed 0; aborted (the supervisor or a watchdog
    stopped the run), or no log from the controller but the station's watchdog fired, 3;
    anything else 1."""
    if status == "completed":
        return EXIT_COMPLETED
    if status == "aborted" or report.get("ended_by") == "watchdog":
        return EXIT_STOPPED
    return EXIT_CRASHED


# ---------------------------------------------------------------------------------------
# run --split.

@dataclasses.dataclass
class SplitOptions:
    """How a split run goes (run's flags)."""
    duration: Optional[float] = None
    force: bool = False
    inject: List[str] = dataclasses.field(default_factory=list)
    max_late: int = DEFAULT_MAX_LATE
    plots: bool = True
    wait: float = 60.0


def _child_env() -> dict:
    """The children import the drake_polish this process runs."""
    env = dict(os.environ)
    root = str(Path(drake_polish.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in env.get("PYTHONPATH", "").split(
        os.pathsep) if p])
    return env


def _tail(path: Path, lines: int = 5) -> str:
    try:
        text = path.read_text().strip().splitlines()
    except OSError:
        return ""
    return " | ".join(text[-lines:])


def run_split(loaded: LoadedScenario, out_dir: Path, options: SplitOptions = SplitOptions(),
              stream=None) -> dict:
    """Runs the scenario as two processes on loopback and writes its results folder;
    returns the metrics. stream: where it says what it does (default the stderr of the
    moment)."""
    stream = sys.stderr if stream is None else stream
    check_split_scenario(loaded)
    parse_faults(options.inject)
    loaded = prepare_scenario(loaded)
    scenario = loaded.scenario
    duration = scenario.duration if options.duration is None else options.duration
    env = _child_env()
    with results_folder(Path(out_dir), options.force) as tmp:
        scratch = tmp / ".split"
        scratch.mkdir()
        station_log, controller_report = scratch / "station.npz", scratch / "controller.json"
        injects = [a for spec in options.inject for a in ("--inject", spec)]
        station_cmd = [sys.executable, "-m", "drake_polish.cli", "station", loaded.source,
                       "--serve", "127.0.0.1:0", "--log", str(station_log),
                       "--duration", repr(duration), "--wait", repr(options.wait)] + injects
        start = time.monotonic()
        with open(scratch / "station.err", "w") as station_err, \
                open(scratch / "controller.err", "w") as controller_err:
            station = subprocess.Popen(station_cmd, stdout=subprocess.PIPE,
                                       stderr=station_err, env=env, text=True)
            controller = None
            try:
                port = _served_port(station, scratch / "station.err", options.wait)
                controller_cmd = [sys.executable, "-m", "drake_polish.bridge.controller_side",
                                  loaded.source, "--station", f"127.0.0.1:{port}",
                                  "--report", str(controller_report),
                                  "--max-late", str(options.max_late),
                                  "--wait", repr(options.wait)] + injects
                controller = subprocess.Popen(controller_cmd, stdout=controller_err,
                                              stderr=controller_err, env=env)
                print(f"  split: station pid {station.pid} on 127.0.0.1:{port}, controller "
                      f"pid {controller.pid}; {duration:g} s of wall-clock time", file=stream)
                limit = duration + options.wait + 30.0
                codes = {"station": _wait(station, start + limit),
                         "controller": _wait(controller, start + limit)}
            finally:
                for process in (station, controller):
                    if process is not None and process.poll() is None:
                        process.kill()
                        process.wait()
        wall = time.monotonic() - start
        outcome = StationOutcome.load(station_log) if station_log.is_file() else None
        report = json.loads(controller_report.read_text()) if controller_report.is_file() \
            else None
        errors = {name: _tail(scratch / f"{name}.err") for name in codes}
        for name, code in codes.items():
            if code not in (0, EXIT_STOPPED) and code >= 0:
                # A process that failed on its own (not killed): its last words.
                print(f"  split: the {name} exited with status {code}: {errors[name]}",
                      file=stream)
        processes = {name: {"exit_code": code, "killed": code is not None and code < 0,
                            "stderr_tail": errors[name]} for name, code in codes.items()}
        metrics = write_split_results(tmp, loaded, outcome, report, options.duration, wall,
                                      processes, options.plots)
        for path in sorted(scratch.iterdir()):
            path.unlink()
        scratch.rmdir()
    return metrics


def _served_port(station, err_path, wait) -> int:
    deadline = time.monotonic() + wait + 60
    while time.monotonic() < deadline:
        line = station.stdout.readline()
        if not line:
            break
        if line.startswith("station: serving on "):
            return int(line.rsplit(":", 1)[1])
    station.wait(5)
    raise DrakePolishError(f"the station process did not start: {_tail(err_path)}")


def _wait(process, deadline) -> Optional[int]:
    try:
        return process.wait(max(0.1, deadline - time.monotonic()))
    except subprocess.TimeoutExpired:
        process.kill()
        return process.wait()


# ---------------------------------------------------------------------------------------
# The results folder.

def merge_logs(outcome: StationOutcome):
    """(times, log, missing ticks): the station's log with the controller's outputs at their
    ticks under the one-process log names (see the module docstring)."""
    times = outcome.times
    log = dict(outcome.log)
    index = {round(float(t), 6): i for i, t in enumerate(outcome.controller_times)}
    picks, last, missing = [], 0, 0
    for t in times:
        i = index.get(round(float(t), 6))
        if i is None:
            missing += 1
            i = last
        picks.append(i)
        last = i
    picks = np.array(picks, dtype=int)
    for name, port in CONTROLLER_SIGNALS.items():
        if port in outcome.controller_log:
            log[name] = outcome.controller_log[port][:, picks]
    # The station's watchdog, where it latched before any abort of the controller's.
    station_status = log["bridge_status"]
    status = log["supervisor_status"].copy()
    overlay = (station_status[0] > 0) & (status[0] == 0)
    status[:, overlay] = station_status[:, overlay]
    log["supervisor_status"] = status
    return times, log, missing


def _outcome_of(times, log, scenario):
    """(status, reason, t_abort) of the merged log."""
    final = SupervisorStatus(log["supervisor_status"][:, -1])
    if not final.aborted:
        return "completed", "", None
    reason = AbortReason(int(final.reason))
    t_abort = float(final.t_abort)
    if reason in BRIDGE_REASONS:
        return "aborted", f"bridge: {reason.message}", t_abort
    return ("aborted", f"supervisor: {reason.message}"
            + abort_detail(log, times, t_abort, scenario), t_abort)


def _named_late_side(reason: str, log, controller: Optional[dict]) -> str:
    """The reason with the late side named, when the controller's report (or, for the
    station's own folder, its BYE) says that a loop behind real time set off the watchdog
    that ended the run (its `cause`, instead of the watchdog's words) or had fallen behind
    before the supervisor's abort (added to the supervisor's words)."""
    cause = (controller or {}).get("cause")
    final = SupervisorStatus(log["supervisor_status"][:, -1])
    if not (cause and final.aborted) or \
            AbortReason(int(final.reason)).name != controller.get("reason"):
        return reason
    if AbortReason(int(final.reason)) in BRIDGE_REASONS:
        return f"bridge: {cause}"
    return f"{reason}; {cause}"


def write_split_results(tmp: Path, loaded: LoadedScenario, outcome: Optional[StationOutcome],
                        controller: Optional[dict], duration: Optional[float], wall: float,
                        processes: Optional[dict] = None, plots: bool = True) -> dict:
    """metrics.json, log.npz, plots/, scenario.yaml and bridge.json of a split run into
    `tmp` (the station's outcome None: it was killed; the controller's report None: it was
    killed, or this is the station's own folder)."""
    scenario = loaded.scenario
    (tmp / "scenario.yaml").write_text(yaml_dump_typed(scenario))
    bridge = bridge_summary(outcome, controller, processes)
    title = f"{scenario.name} ({law_label(scenario.controller)}, split)"
    if outcome is None or outcome.controller_times.size == 0:
        who = "station" if outcome is None else "controller"
        reason = (f"the {who} process ended before it logged anything"
                  if outcome is not None else "the station process was killed or failed: "
                  "no log (the station holds it)")
        if controller is not None and controller.get("reason") not in (None, "NONE"):
            reason += f"; the controller stopped with {controller['reason']} at t = " \
                      f"{controller.get('t_end', float('nan')):.2f} s"
        metrics = {"scenario": scenario.name, "source": loaded.source, "seed": scenario.seed,
                   "law": law_label(scenario.controller), "split": True, "status": "failed",
                   "reason": reason,
                   "t_end": controller.get("t_end") if controller else None}
        bridge["outcome"] = {"status": "failed", "reason": reason}
    else:
        times, log, missing = merge_logs(outcome)
        bridge["controller_log_ticks_missing"] = missing
        if times.size > 1:  # the data first: the log, then what is computed from it
            np.savez_compressed(tmp / "log.npz", time=times, **log)
        status, reason, t_abort = _outcome_of(times, log, scenario)
        reason = _named_late_side(reason, log, controller
                                  or outcome.report.get("controller_bye"))
        t_end = float(outcome.report["t_end"])
        result = SimulationResult(
            times=times, log=log, status=status, reason=reason, t_abort=t_abort, t_end=t_end,
            wall_time_s=wall, real_time_factor=t_end / wall if wall > 0 else None,
            controller_tick_us_median=(controller or {}).get("controller_tick_us_median",
                                                             float("nan")),
            X_W_base=outcome.X_W_base, X_W_part=outcome.X_W_part)
        metrics = polishing_metrics(scenario, result, loaded.source, loaded.warnings, duration)
        metrics["split"] = True
        bridge["outcome"] = {"status": status, "reason": reason, "t_abort": t_abort}
    (tmp / "metrics.json").write_text(json.dumps(_json_safe(metrics), indent=2) + "\n")
    (tmp / "bridge.json").write_text(json.dumps(_json_safe(bridge), indent=2) + "\n")
    if plots and outcome is not None and outcome.controller_times.size and times.size > 1:
        phases = [p for p in metrics.get("phases", []) if not p.get("too_short")]
        try:  # a view of the results: a figure that fails loses nothing
            write_run_plots(times, log, scenario.controller.level1.fz_ref, tmp / "plots", title,
                        scenario.controller.force_law == "sliding_mode",
                        phases=[PhaseConfig(p["name"], p["t0"], p["t1"]) for p in phases])
        except Exception as e:  # noqa: BLE001
            print(f"warning: plots/ was not written ({type(e).__name__}: {e})",
                  file=sys.stderr)
    write_page_or_warn(write_run_page, tmp)
    return metrics


def bridge_summary(outcome: Optional[StationOutcome], controller: Optional[dict],
                   processes: Optional[dict] = None) -> dict:
    """bridge.json: each stream's latency, inter-arrival and drops (measured where it is
    received), each loop's deadline lateness, the watchdog events, and both sides' reports."""
    station = outcome.report if outcome is not None else None
    streams = {}
    if controller is not None:
        for name in ("status", "wrench"):
            streams[name] = dict(controller["received"][name],
                                 direction="station -> controller")
    if station is not None:
        for name in ("command", "log"):
            streams[name] = dict(station["received"][name], direction="controller -> station")
    events = sorted((station or {}).get("watchdog_events", [])
                    + [e for e in (controller or {}).get("watchdog_events", [])
                       if e.get("side") == "controller"], key=lambda e: e.get("t", 0.0))
    summary = {
        "transport": TRANSPORT,
        "clock": "time.monotonic() of one machine: send time in the header, receive time "
                 "from the kernel (SO_TIMESTAMPNS) where available",
        "streams": streams,
        "deadlines": {"station": (station or {}).get("deadlines"),
                      "controller": (controller or {}).get("deadlines")},
        "command_delay_ms": (station or {}).get("command_delay_ms"),
        "controller_tick_work_ms": (controller or {}).get("tick_work_ms"),
        "wrench_playback": (controller or {}).get("wrench_playback"),
        "status_on_time_fraction": (controller or {}).get("status_on_time_fraction"),
        "watchdog_events": events,
        "faults": sorted(set((station or {}).get("faults", [])
                             + (controller or {}).get("faults", []))),
        "station": station,
        "controller": controller,
    }
    if processes is not None:
        summary["processes"] = processes
    return summary


def cmd_run_split(args, stream=None) -> int:
    """`run SCENARIO --split`: one scenario, its folder (--out, default results/NAME);
    what it says goes to `stream` (default the stderr of the moment)."""
    stream = sys.stderr if stream is None else stream
    if not args.split:
        raise UsageError("--inject and --max-late are for a split run: add --split",
                         key="--inject" if args.inject else "--max-late")
    if len(args.scenarios) != 1:
        raise UsageError("--split runs one scenario (the station and the controller "
                         "processes of it)", key="--split")
    _check_duration(args.duration)
    if args.max_late is not None and args.max_late < 1:
        raise UsageError(f"{args.max_late} must be a whole number >= 1", key="--max-late",
                         value=args.max_late)
    parse_faults(args.inject)
    path = resolve_shipped(args.scenarios[0], "scenario")
    out = Path(args.out) if args.out else Path("results") / path.stem
    from drake_polish.results.folders import check_target
    check_target(out, "run", args.force)
    loaded = load_scenario(path)
    check_split_scenario(loaded)
    for warning in loaded.warnings:
        print(f"warning: {warning}", file=stream)
    metrics = run_split(loaded, out, SplitOptions(
        duration=args.duration, force=args.force, inject=list(args.inject or []),
        max_late=args.max_late or DEFAULT_MAX_LATE), stream)
    if metrics.get("reason"):
        print(f"{path.stem}: {metrics['reason']}", file=stream)
    print(f"{path.stem}: {metrics.get('status', 'completed')} (split) -> {out}/metrics.json, "
          f"{out}/bridge.json")
    return split_exit_status(metrics, json.loads((out / "bridge.json").read_text()))


def split_exit_status(metrics: dict, bridge: dict) -> int:
    """run --split's exit status (drake_polish.errors): 1 if a process failed on its own (it
    exited with a status other than 0 and 3: its last words are printed), else 0 for a
    completed run and 3 for an aborted one (the supervisor or a watchdog stopped it) or a
    failed one that a watchdog stopped (a process killed: the other side's watchdog fired);
    1 for a failed run that no watchdog stopped."""
    codes = [p.get("exit_code") for p in (bridge.get("processes") or {}).values()]
    if any(code is not None and code > 0 and code != EXIT_STOPPED for code in codes):
        return EXIT_CRASHED
    status = metrics.get("status")
    if status == "completed":
        return EXIT_COMPLETED
    if status == "aborted":
        return EXIT_STOPPED
    controller, station = bridge.get("controller") or {}, bridge.get("station") or {}
    if controller.get("status") == "stopped" or station.get("ended_by") == "watchdog":
        return EXIT_STOPPED
    return EXIT_CRASHED
