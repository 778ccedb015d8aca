"""`drake-polish run`: scenarios into their results folders (the main job with none)."""

import math
import os
import sys
from pathlib import Path

from drake_polish.cli.parser import check_duration, examples
from drake_polish.errors import (EXIT_COMPLETED, EXIT_CRASHED, EXIT_STOPPED, UsageError)

NAME = "run"
HELP = "run scenarios and write their results folders"
DESCRIPTION = ("Run scenarios and write their results folders (metrics.json, log.npz, "
               "plots/, recording.html).")
EXAMPLES = examples(
    "drake-polish run                                   # the main job, into results/",
    "drake-polish run comparison_asg --out results/asg  # one scenario: --out is its folder",
    "drake-polish run dynamic reorientation --out results   # several: one folder each",
    "drake-polish run raster_flat --plan-only --out results/plan  # the path alone")

# The main job: Section 8.2's comparison for every force law, the paper's two and the baselines.
COMPARISON = ("comparison_fsg", "comparison_asg", "comparison_admittance", "comparison_pi",
              "comparison_impedance")

# Flags that cannot be given together, and why: refused in one line before anything starts
# (a flag that would be ignored is refused, never dropped silently).
EXCLUSIVE = (
    ("--split", "--meshcat", "a split run's two processes serve no live viewer"),
    ("--split", "--graphviz", "a split run's diagram is two diagrams in two processes"),
    ("--split", "--plan-only", "--plan-only simulates nothing"),
    ("--split", "--jobs", "a split run is one scenario in two processes"),
    ("--split", "--realtime-rate", "a split run is paced at wall-clock time"),
    ("--split", "--removal", "a split run writes no removal map"),
    ("--plan-only", "--removal", "--plan-only simulates nothing, so nothing is removed"),
    ("--plan-only", "--meshcat", "--plan-only simulates nothing"),
    ("--plan-only", "--graphviz", "--plan-only builds no diagram"),
    ("--plan-only", "--no-recording", "--plan-only records nothing"),
    ("--plan-only", "--realtime-rate", "--plan-only simulates nothing"),
    ("--plan-only", "--jobs", "--plan-only simulates nothing"),
)
# Flags that mean something only beside another one.
REQUIRES = (
    ("--realtime-rate", "--meshcat", "it paces a live --meshcat run"),
    ("--inject", "--split", "faults on the bridge are for a split run"),
    ("--max-late", "--split", "late ticks are counted by a split run's controller"),
)


def add_arguments(run):
    run.add_argument("scenarios", nargs="*", metavar="SCENARIO",
                     help="scenario files or names of shipped ones (default: the Section 8.2 "
                          "comparison for FSG, ASG, admittance, PI and impedance, plus a "
                          "comparison table)")
    run.add_argument("--out", metavar="DIR",
                     help="with one scenario, its results folder; with several (or none), "
                          "the folder that gets one results folder per scenario "
                          "(default: results/<scenario>)")
    run.add_argument("--duration", type=float, metavar="S",
                     help="simulated seconds (default: the scenario's)")
    run.add_argument("--no-recording", action="store_true", help="skip the Meshcat recording")
    run.add_argument("--graphviz", action="store_true", help="write the diagram's graph")
    run.add_argument("--meshcat", action="store_true", help="watch the run live in Meshcat "
                     "(prints its URL; paced at --realtime-rate; one run at a time; the "
                     "viewer stays open, replaying the run, until Ctrl-C)")
    run.add_argument("--realtime-rate", type=float, default=1.0, metavar="RATE",
                     help="with --meshcat, the pace: 1 = real time (default), 0 = as fast as "
                          "it goes")
    run.add_argument("--force", action="store_true",
                     help="replace an earlier run's results folder (never anything else)")
    run.add_argument("--plan-only", action="store_true",
                     help="plan a scenario's tool path (raster, spiral, boundary, waypoints): "
                          "print its length and time, write path.json and plots/path.png, "
                          "simulate nothing")
    run.add_argument("--removal", action="store_true",
                     help="also map what the surface gets (Preston's law; removal.npz, "
                          "plots/removal.png): the scenario's process: section, or its "
                          "defaults (process: {}) where it has none")
    run.add_argument("--jobs", type=int, metavar="N",
                     help="scenarios run at once, one worker process each (default: one per "
                          "core, at most one per scenario)")
    run.add_argument("--split", action="store_true",
                     help="run the station and the controller as two processes on loopback, "
                          "paced at wall-clock time (one scenario; adds bridge.json; see "
                          "docs/bridge.md)")
    run.add_argument("--inject", action="append", metavar="FAULT",
                     help="with --split, a fault on the bridge: drop:wrench:0.1, "
                          "delay:status:0.05, stop:command:T, kill:controller:T, "
                          "stall:controller:T:S, slow:controller:T:S (repeatable)")
    run.add_argument("--max-late", type=int, metavar="K",
                     help="with --split, late ticks in a row that stop the controller "
                          "(OVERRUN; default 5)")


def check_flags(args, parser):
    """Every pair of flags that cannot combine, refused before anything is read or run."""
    from drake_polish.cli.parser import check_exclusive, check_requires
    check_requires(args, parser, REQUIRES)
    check_exclusive(args, parser, EXCLUSIVE)
    if args.jobs is not None and args.jobs > 1 and (args.meshcat or args.graphviz):
        flag = "--meshcat" if args.meshcat else "--graphviz"
        raise UsageError(f"--jobs {args.jobs} and {flag} cannot be used together: "
                         + ("a live viewer shows one run at a time" if args.meshcat else
                            "the graph is of the diagram in this process"))


def exit_status(statuses) -> int:
    """A batch's exit status: a failed run is a crash (1), a stopped one 3, else 0."""
    statuses = list(statuses)
    if "failed" in statuses:
        return EXIT_CRASHED
    if "aborted" in statuses:
        return EXIT_STOPPED
    return EXIT_COMPLETED


def load(path: Path, removal: bool = False):
    """A scenario file loaded and checked; with --removal, with a process: section (its
    defaults where the file has none)."""
    from drake_polish.config_io import data_kind, read_scenario_data
    from drake_polish.scenario import scenario_from_data
    data = read_scenario_data(path)
    if removal:
        if data_kind(data, str(path)) != "polishing":
            raise UsageError("--removal maps a polishing run's surface; this is a "
                             f"{data_kind(data, str(path))} scenario", file=path,
                             key="--removal")
        if data.get("process") is None:
            data = dict(data, process={})
    return scenario_from_data(data, str(path))


def _report_stopped(results):
    """One line on stderr for every run that did not complete, with why."""
    import sys
    for name, (metrics, target) in results.items():
        status = metrics.get("status", "completed")
        if status != "completed":
            t = metrics.get("t_abort") or metrics.get("t_end") or float("nan")
            verb = {"aborted": "was stopped", "interrupted": "was interrupted"}.get(status,
                                                                                  status)
            print(f"drake-polish: {name} {verb} at t = {t:.2f} s: "
                  f"{metrics.get('reason') or status} ({target})", file=sys.stderr)


def _refuse_split_plan(args):
    """A dwell plan's loop measures each iteration's removal map, which a split run does
    not write: refused in one line (a scenario that cannot be read is the split's to say)."""
    if len(args.scenarios) != 1:
        return
    from drake_polish.config_io import read_scenario_data, resolve_shipped
    try:
        path = resolve_shipped(args.scenarios[0], "scenario")
        process = read_scenario_data(path).get("process") or {}
    except Exception:  # noqa: BLE001 -- the split run reports it in its own words
        return
    if isinstance(process, dict) and process.get("plan") is not None:
        raise UsageError("a split run writes no removal map, which a dwell plan's loop "
                         "(process.plan) measures: run it without --split", file=path,
                         key="--split")


def main(args) -> int:
    check_flags(args, args.parser)
    if args.split:
        _refuse_split_plan(args)
        from drake_polish.bridge.split import cmd_run_split
        return cmd_run_split(args)
    from drake_polish.results.folders import check_file_target, check_target, run_targets
    from drake_polish.runs.batch import run_batch
    from drake_polish.runs.run import RunOptions
    from drake_polish.config_io import resolve_shipped
    from drake_polish.scenario import prepare_scenario
    from drake_polish.views.comparison import is_comparison_table, write_comparison
    from drake_polish.views.pages import is_page, write_comparison_page, write_page_or_warn
    names = args.scenarios or list(COMPARISON)
    paths = [resolve_shipped(n, "scenario") for n in names]
    check_duration(args.duration)
    out = Path(args.out) if args.out else Path("results")
    single = bool(len(paths) == 1 and args.scenarios and args.out)
    stems = [p.stem for p in paths]
    twice = sorted({stem for stem in stems if stems.count(stem) > 1})
    if twice and not single:  # one folder per name: the second would replace the first
        raise UsageError(f"names {', '.join(twice)} twice (two files of one name): each run "
                         f"goes to --out/<name>; run them with separate --out",
                         key="SCENARIO", value=twice[0])
    targets = run_targets(out, stems, single)
    # Refuse before anything runs: --force replaces only earlier run folders (and the
    # main job's comparison table), never anything else a user has.
    for path, target in zip(paths, targets):
        check_target(target, "run", args.force, suggestion=out / path.stem if single else None)
    if not args.scenarios:
        elsewhere = (f"the main job writes comparison.md and index.html into --out ({out}): "
                     f"give another --out")
        check_file_target(out / "comparison.md", args.force, is_comparison_table, elsewhere)
        check_file_target(out / "index.html", args.force, is_page, elsewhere)
    if not (args.realtime_rate >= 0 and math.isfinite(args.realtime_rate)):
        raise UsageError(f"{args.realtime_rate} must be a finite number >= 0 (0: as fast as "
                         f"it goes)", key="--realtime-rate", value=args.realtime_rate)
    jobs = args.jobs if args.jobs is not None else min(len(paths), os.cpu_count() or 1)
    if jobs < 1:
        raise UsageError(f"{jobs} must be a whole number >= 1", key="--jobs", value=jobs)
    # Every scenario is checked and prepared (its part, its start) before the first runs;
    # a raster's `spacing: auto` has its footprint measured first (not for a plan alone,
    # which simulates nothing: it is refused with the command that measures it).
    loaded = [load(path, args.removal) for path in paths]
    if not args.plan_only:
        from drake_polish.runs.tif import measure_auto_spacing
        loaded = [measure_auto_spacing(each, jobs) for each in loaded]
    loaded = [prepare_scenario(each) for each in loaded]
    if args.plan_only:
        from drake_polish.cli.plan import plan_only
        return plan_only(paths, loaded, targets, args.force, args.duration)
    options = RunOptions(duration=args.duration, recording=not args.no_recording,
                         graphviz=args.graphviz, force=args.force, meshcat=args.meshcat,
                         realtime_rate=args.realtime_rate, hold_viewer=args.meshcat)
    if args.meshcat or args.graphviz:
        jobs = 1  # one live viewer at a time; the graph is of the diagram in this process
    from drake_polish.cli.parser import terminate_as_interrupt
    from drake_polish.runs.dwell import has_plan, run_dwell
    # A scenario with a dwell plan runs its closed loop here, one iteration after another.
    planned = [i for i, scenario in enumerate(loaded) if has_plan(scenario)]
    plain = [i for i in range(len(paths)) if i not in planned]
    with terminate_as_interrupt():
        results = run_batch([paths[i] for i in plain], [loaded[i] for i in plain],
                            [targets[i] for i in plain], options, jobs)
        for i in planned:
            print(f"{paths[i]} -> {targets[i]} (a dwell plan in closed loop)", file=sys.stderr)
            results[paths[i].stem] = (run_dwell(loaded[i], targets[i], options), targets[i])
    _report_stopped(results)
    for name, (metrics, target) in results.items():
        print(f"{name}: {metrics.get('status', 'completed')} -> {target}/metrics.json")
    if not args.scenarios:
        table = write_comparison({n: m for n, (m, _) in results.items()}, out / "comparison.md")
        print(table)
        page = write_page_or_warn(write_comparison_page, out, list(results))
        if page is not None:
            print(f"The runs side by side: {page}")
    return exit_status(m.get("status", "completed") for m, _ in results.values())
