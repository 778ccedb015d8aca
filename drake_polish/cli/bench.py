"""`drake-polish bench`: the defaults' speed and accuracy beside a 1 ms reference."""

import argparse
import math
from pathlib import Path

from drake_polish.cli.parser import check_duration, examples
from drake_polish.errors import EXIT_COMPLETED, UsageError

NAME = "bench"
HELP = "speed and accuracy of the defaults beside a 1 ms reference"
DESCRIPTION = ("Measure a scenario's speed (real-time factor, the controller's tick, where a "
               "step's time goes) and its accuracy beside the same scenario at a 1 ms plant "
               "step, or what its removal map costs (--removal; --in-turn: both runs in one "
               "process, in turn, the steadier measure).")
EXAMPLES = examples("drake-polish bench                       # comparison_asg",
                    "drake-polish bench comparison_fsg comparison_asg --duration 30",
                    "drake-polish bench raster_flat --removal --duration 60",
                    "drake-polish bench raster_flat --in-turn --repeat 3",
                    "drake-polish bench comparison_asg curved_cylinder raster_flat+removal")


EXCLUSIVE = (("--in-turn", "--serial", "--in-turn runs both in one process, in turn"),
             ("--in-turn", "--window", "--in-turn runs no instrumented window"))
REQUIRES = (("--force", "--json", "--force replaces an earlier bench's --json file"),)


def add_arguments(bench):
    bench.add_argument("scenarios", nargs="*", metavar="SCENARIO",
                       help="scenario files or shipped names (default: comparison_asg); "
                            "NAME+removal: that one with and without its removal map")
    bench.add_argument("--duration", type=float, metavar="S",
                       help="simulated seconds (default: the scenario's)")
    bench.add_argument("--window", type=float, default=10.0, metavar="S",
                       help="seconds of the instrumented run that splits a step (default 10)")
    bench.add_argument("--removal", action="store_true",
                       help="the scenario with its removal map and without it (what the "
                            "map costs), instead of beside the 1 ms reference")
    bench.add_argument("--in-turn", action="store_true",
                       help="the removal map's cost with both runs in this process, advanced "
                            "in turn chunk by chunk (steadier than two processes)")
    bench.add_argument("--repeat", type=int, default=1, metavar="N",
                       help="run every scenario N times, in rounds, and report the medians "
                            "(default 1)")
    bench.add_argument("--json", metavar="FILE", help="also write the measurements to FILE")
    bench.add_argument("--force", action="store_true",
                       help="replace an earlier bench's --json file")
    # For the maintainers: regenerate the bench section of docs/performance.md.
    bench.add_argument("--readme", help=argparse.SUPPRESS)
    bench.add_argument("--serial", action="store_true",
                       help="run the two configurations one after the other")


def main(args) -> int:
    from drake_polish.bench.bench import main_bench, split_removal_suffix
    from drake_polish.config_io import resolve_shipped
    from drake_polish.cli.parser import check_exclusive, check_requires
    check_requires(args, args.parser, REQUIRES)
    check_exclusive(args, args.parser, EXCLUSIVE)
    if args.in_turn and args.readme:  # --readme is the maintainers' (not in the tables)
        raise UsageError("--in-turn and --readme cannot be used together: the page's bench "
                         "section is the two-process bench's")
    check_duration(args.duration)
    if not (args.window > 0 and math.isfinite(args.window)):
        raise UsageError(f"{args.window} must be a finite number > 0 s", key="--window",
                         value=args.window)
    if args.repeat < 1:
        raise UsageError(f"{args.repeat} must be a whole number >= 1", key="--repeat",
                         value=args.repeat)
    names = args.scenarios or ["comparison_asg"]
    for name in names:
        resolve_shipped(split_removal_suffix(name)[0], "scenario")
    if args.json:
        from drake_polish.bench.bench import is_bench_json
        from drake_polish.results.folders import check_file_target
        check_file_target(Path(args.json), args.force, is_bench_json)
    print(main_bench(names, args.duration, args.window, args.json, args.readme,
                     parallel=not args.serial, removal=args.removal, repeat=args.repeat,
                     in_turn=args.in_turn))
    return EXIT_COMPLETED
