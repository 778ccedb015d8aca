"""The `drake-polish` command line.

    drake-polish run [SCENARIO ...] [--out DIR] [--duration S] [--no-recording] [--graphviz] [--force]
    drake-polish sweep SWEEP.yaml [--out DIR] [--workers N] [--scheduler ADDR] [--resume]
                       [--force] [--duration S] [--recording]
    drake-polish map DIR
    drake-polish bench [SCENARIO ...] [--duration S] [--window S] [--json F] [--readme F]
    drake-polish fk Q1 ... Q7 [--json]
    drake-polish design [--f-fc HZ] [--f-rc HZ] [...]

Bad input (a DrakePolishError) gets one line on stderr and exit status 2; a bug gets its
traceback and exit status 1; Ctrl-C exit status 130.
"""

import argparse
import json
import math
import os
import sys
import traceback
from pathlib import Path

from drake_polish.errors import DrakePolishError, UsageError

# The main job: Section 8.2's comparison for every force law, the paper's two and the baselines.
COMPARISON = ("comparison_fsg", "comparison_asg", "comparison_admittance", "comparison_pi",
              "comparison_impedance")


def resolve_scenario(name: str) -> Path:
    """A scenario path as given, or the name of one shipped in diagrams/."""
    from drake_polish.experiments.scenarios import resolve_scenario as resolve
    return resolve(name)


def cmd_run(args) -> int:
    from drake_polish.experiments.batch import run_batch
    from drake_polish.experiments.report import write_comparison
    from drake_polish.experiments.run import RunOptions
    from drake_polish.experiments.scenarios import load_scenario, prepare_scenario
    names = args.scenarios or list(COMPARISON)
    paths = [resolve_scenario(n) for n in names]
    if args.duration is not None and not (args.duration > 0 and math.isfinite(args.duration)):
        raise UsageError(f"{args.duration} must be a finite number > 0 s", key="--duration",
                         value=args.duration)
    out = Path(args.out) if args.out else Path("results")
    single = len(paths) == 1 and args.scenarios
    targets = [out if single and args.out else out / p.stem for p in paths]
    if not args.force:
        # Refuse before anything runs: earlier results are never silently overwritten.
        for target in targets + ([] if args.scenarios else [out / "comparison.md"]):
            if target.exists():
                raise UsageError("exists; choose another --out or pass --force to replace it",
                                 file=target)
    if not (args.realtime_rate >= 0 and math.isfinite(args.realtime_rate)):
        raise UsageError(f"{args.realtime_rate} must be a finite number >= 0 (0: as fast as "
                         f"it goes)", key="--realtime-rate", value=args.realtime_rate)
    jobs = args.jobs if args.jobs is not None else min(len(paths), os.cpu_count() or 1)
    if jobs < 1:
        raise UsageError(f"{jobs} must be a whole number >= 1", key="--jobs", value=jobs)
    # Every scenario is checked and prepared (its part, its start) before the first runs.
    loaded = [prepare_scenario(load_scenario(path)) for path in paths]
    options = RunOptions(duration=args.duration, recording=not args.no_recording,
                         graphviz=args.graphviz, force=args.force, meshcat=args.meshcat,
                         realtime_rate=args.realtime_rate)
    if args.meshcat or args.graphviz:
        jobs = 1  # one live viewer at a time; the graph is of the diagram in this process
    results = run_batch(paths, loaded, targets, options, jobs)
    for name, (metrics, target) in results.items():
        print(f"{name}: {metrics.get('status', 'completed')} -> {target}/metrics.json")
    if not args.scenarios:
        table = write_comparison({n: m for n, (m, _) in results.items()}, out / "comparison.md")
        print(table)
    return 0


def cmd_fk(args) -> int:
    import numpy as np
    if len(args.q) != 7:
        raise UsageError(f"fk needs 7 joint angles (rad), got {len(args.q)}")
    try:
        q = np.array([float(v) for v in args.q])
    except ValueError as e:
        raise UsageError(f"fk: joint angles must be numbers ({e})") from e
    if not np.all(np.isfinite(q)):
        raise UsageError("fk: joint angles must be finite numbers")
    from drake_polish.kinematics import forward_kinematics_report
    report = forward_kinematics_report(q)
    if args.json:
        print(json.dumps(report))
    else:
        for key, value in report.items():
            print(f"{key}:\n{np.array2string(np.array(value), precision=6, suppress_small=True)}")
    return 0


def cmd_sweep(args) -> int:
    from drake_polish.experiments.scenarios import resolve_sweep
    from drake_polish.experiments.sweep import SweepOptions, run_sweep
    from drake_polish.experiments.sweep_spec import load_sweep
    if args.duration is not None and not (args.duration > 0 and math.isfinite(args.duration)):
        raise UsageError(f"{args.duration} must be a finite number > 0 s", key="--duration",
                         value=args.duration)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"{args.workers} must be a whole number >= 1", key="--workers",
                         value=args.workers)
    if args.scheduler and args.workers is not None:
        raise UsageError("--workers sizes the local cluster; with --scheduler the cluster's "
                         "own workers run the sweep", key="--workers")
    sweep = load_sweep(resolve_sweep(args.sweep))
    out = Path(args.out) if args.out else Path("results") / sweep.name
    summary = run_sweep(sweep, out, SweepOptions(
        workers=args.workers, scheduler=args.scheduler, resume=args.resume, force=args.force,
        duration=args.duration, recording=args.recording))
    print(f"{sweep.name}: {summary['total']} runs ({summary['skipped']} already done, "
          f"{summary['ran']} run now, {summary['failed']} failed) in "
          f"{summary['wall_s']:.1f} s -> {out}/runs.csv, {out}/summary.md"
          + (f", {out}/map.md" if sweep.map is not None else ""))
    return 0


def cmd_map(args) -> int:
    from drake_polish.experiments.maps import rewrite_map
    for path in rewrite_map(Path(args.folder)):
        print(path)
    return 0


def cmd_bench(args) -> int:
    from drake_polish.experiments.bench import main_bench
    if args.duration is not None and not (args.duration > 0 and math.isfinite(args.duration)):
        raise UsageError(f"{args.duration} must be a finite number > 0 s", key="--duration",
                         value=args.duration)
    if not (args.window > 0 and math.isfinite(args.window)):
        raise UsageError(f"{args.window} must be a finite number > 0 s", key="--window",
                         value=args.window)
    names = args.scenarios or ["comparison_asg"]
    for name in names:
        resolve_scenario(name)
    print(main_bench(names, args.duration, args.window, args.json, args.readme,
                     parallel=not args.serial))
    return 0


def cmd_design(args) -> int:
    from drake_polish.design_cli import run_design
    return run_design(args)


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-polish",
        description="Force-controlled robotic polishing on Drake: adaptive sliding-mode "
                    "force control with task priority (Solanes et al.).")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run scenarios and write their results folders")
    run.add_argument("scenarios", nargs="*", metavar="SCENARIO",
                     help="scenario files or names of shipped ones (default: the Section 8.2 "
                          "comparison for FSG, ASG, admittance, PI and impedance, plus a "
                          "comparison table)")
    run.add_argument("--out", help="results folder (default: results/<scenario>)")
    run.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    run.add_argument("--no-recording", action="store_true", help="skip the Meshcat recording")
    run.add_argument("--graphviz", action="store_true", help="write the diagram's graph")
    run.add_argument("--meshcat", action="store_true", help="watch the run live in Meshcat "
                     "(prints its URL; paced at --realtime-rate; runs one at a time)")
    run.add_argument("--realtime-rate", type=float, default=1.0,
                     help="with --meshcat, the pace: 1 = real time (default), 0 = as fast as "
                          "it goes")
    run.add_argument("--force", action="store_true", help="replace an existing results folder")
    run.add_argument("--jobs", type=int, help="scenarios run at once, one process each "
                                              "(default: one per core, at most one per "
                                              "scenario)")
    run.set_defaults(func=cmd_run)
    sweep = sub.add_parser("sweep", help="run a grid of scenario variants on Dask")
    sweep.add_argument("sweep", metavar="SWEEP.yaml", help="a sweep file (kind: sweep) or "
                                                          "the name of a shipped one")
    sweep.add_argument("--out", help="the sweep's folder (default: results/<sweep name>)")
    sweep.add_argument("--workers", type=int, help="local worker processes (default: one "
                                                   "per core)")
    sweep.add_argument("--scheduler", help="an existing Dask scheduler, e.g. "
                                           "tcp://host:8786 (no local cluster)")
    sweep.add_argument("--resume", action="store_true", help="continue an existing folder: "
                       "skip finished runs, rerun failed or missing ones")
    sweep.add_argument("--force", action="store_true", help="replace an existing folder")
    sweep.add_argument("--duration", type=float, help="simulated seconds of every run")
    sweep.add_argument("--recording", action="store_true", help="write each run's recording")
    sweep.set_defaults(func=cmd_sweep)
    map_ = sub.add_parser("map", help="rewrite a finished sweep folder's map (map.md, "
                                       "plots/map.png) from its runs.csv")
    map_.add_argument("folder", metavar="DIR", help="a sweep's folder")
    map_.set_defaults(func=cmd_map)
    bench = sub.add_parser("bench", help="speed and accuracy of the defaults beside a 1 ms "
                                          "reference")
    bench.add_argument("scenarios", nargs="*", metavar="SCENARIO",
                       help="scenario files or shipped names (default: comparison_asg)")
    bench.add_argument("--duration", type=float, help="simulated seconds (default: the "
                                                      "scenario's)")
    bench.add_argument("--window", type=float, default=10.0,
                       help="seconds of the instrumented run that splits a step (default 10)")
    bench.add_argument("--json", help="also write the measurements to this file")
    bench.add_argument("--readme", help="replace the bench section of this README")
    bench.add_argument("--serial", action="store_true",
                       help="run the two configurations one after the other")
    bench.set_defaults(func=cmd_bench)
    fk = sub.add_parser("fk", help="forward kinematics and Jacobians at a configuration")
    fk.add_argument("q", nargs="*", metavar="Q", help="7 joint angles (rad)")
    fk.add_argument("--json", action="store_true", help="print one JSON object")
    fk.set_defaults(func=cmd_fk)
    design = sub.add_parser("design", help="Section 6: propose or check control parameters")
    try:
        from drake_polish.design_cli import add_design_arguments
        add_design_arguments(design)
    except ImportError:
        pass
    design.set_defaults(func=cmd_design)
    return parser


def main(argv=None) -> int:
    parser = make_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse already printed its one-line usage error.
        return 2 if e.code not in (0, None) else 0
    try:
        return args.func(args)
    except DrakePolishError as e:
        print(f"drake-polish: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("drake-polish: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (e.g. `| head`): not an error of ours.
        sys.stdout = open(os.devnull, "w")
        return 0
    except Exception:  # a bug: the traceback is what a report needs
        traceback.print_exc()
        return 1


if __name__ == "__main__":
    sys.exit(main())
