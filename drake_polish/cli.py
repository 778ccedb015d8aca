"""The `drake-polish` command line.

    drake-polish run [SCENARIO ...] [--out DIR] [--duration S] [--no-recording] [--graphviz] [--force]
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

COMPARISON = ("comparison_fsg", "comparison_asg")


def packaged_scenarios_dir() -> Path:
    from drake_polish.model_paths import scenarios_dir
    return scenarios_dir()


def resolve_scenario(name: str) -> Path:
    """A scenario path as given, or the name of one shipped in diagrams/."""
    path = Path(name)
    if path.is_file():
        return path
    for candidate in (packaged_scenarios_dir() / name, packaged_scenarios_dir() / f"{name}.yaml"):
        if candidate.is_file():
            return candidate
    shipped = sorted(p.stem for p in packaged_scenarios_dir().glob("*.yaml"))
    raise UsageError(f"no such scenario file (shipped scenarios: {', '.join(shipped)})",
                     file=name)


def cmd_run(args) -> int:
    from drake_polish.runner import RunOptions, run_scenario
    from drake_polish.scenario import load_scenario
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
    # Every scenario is checked before the first one runs.
    loaded = [load_scenario(path) for path in paths]
    options = RunOptions(duration=args.duration, recording=not args.no_recording,
                         graphviz=args.graphviz, force=args.force)
    results = {}
    for path, scenario, target in zip(paths, loaded, targets):
        print(f"{path} -> {target}", file=sys.stderr)
        results[path.stem] = (run_scenario(scenario, target, options), target)
    for name, (metrics, target) in results.items():
        print(f"{name}: {metrics.get('status', 'completed')} -> {target}/metrics.json")
    if not args.scenarios:
        from drake_polish.report import write_comparison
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
                          "comparison, FSG and ASG, plus a comparison table)")
    run.add_argument("--out", help="results folder (default: results/<scenario>)")
    run.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    run.add_argument("--no-recording", action="store_true", help="skip the Meshcat recording")
    run.add_argument("--graphviz", action="store_true", help="write the diagram's graph")
    run.add_argument("--force", action="store_true", help="replace an existing results folder")
    run.set_defaults(func=cmd_run)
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
