"""`drake-polish sweep`: a grid of scenario variants on Dask."""

from pathlib import Path

from drake_polish.cli.parser import check_at_least, check_duration, examples, executor_options
from drake_polish.errors import EXIT_COMPLETED

NAME = "sweep"
HELP = "run a grid of scenario variants on Dask"
DESCRIPTION = ("Run every combination of a sweep file's axes over its base scenario, on "
               "Dask (a local cluster, or --scheduler).")
EXAMPLES = examples("drake-polish sweep law_by_seed --out results/law_by_seed",
                    "drake-polish sweep law_by_seed --out results/law_by_seed --resume",
                    "drake-polish sweep my_sweep.yaml --scheduler tcp://10.0.0.1:8786")
EXCLUSIVE = (("--scheduler", "--workers", "--workers sizes the local cluster; with "
              "--scheduler the cluster's own workers run the sweep"),
             ("--resume", "--force", "--resume continues the folder, --force replaces it"))


def add_arguments(sweep):
    sweep.add_argument("sweep", metavar="SWEEP", help="a sweep file (kind: sweep) or the name "
                                                      "of a shipped one")
    sweep.add_argument("--out", metavar="DIR",
                       help="the sweep's folder (default: results/<sweep name>)")
    executor_options(sweep, workers="local worker processes (default: one per core)",
                     resume="continue an earlier sweep's folder: skip finished runs, rerun "
                            "failed or missing ones",
                     force="replace an earlier sweep's folder (never anything else)")
    sweep.add_argument("--duration", type=float, metavar="S",
                       help="simulated seconds of every run")
    sweep.add_argument("--recording", action="store_true", help="write each run's recording")


def main(args) -> int:
    from drake_polish.cli.parser import check_exclusive
    from drake_polish.config_io import resolve_shipped
    from drake_polish.sweeps.spec import load_sweep
    from drake_polish.sweeps.sweep import SweepOptions, run_sweep
    check_exclusive(args, args.parser, EXCLUSIVE)
    check_duration(args.duration)
    check_at_least(args.workers, 1, "--workers")
    sweep = load_sweep(resolve_shipped(args.sweep, "sweep"))
    out = Path(args.out) if args.out else Path("results") / sweep.name
    summary = run_sweep(sweep, out, SweepOptions(
        workers=args.workers, scheduler=args.scheduler, resume=args.resume, force=args.force,
        duration=args.duration, recording=args.recording))
    print(f"{sweep.name}: {summary['total']} runs ({summary['skipped']} already done, "
          f"{summary['ran']} run now; {summary['completed']} completed, "
          f"{summary['aborted']} aborted, {summary['failed']} failed) in "
          f"{summary['wall_s']:.1f} s -> {out}/runs.csv, {out}/summary.md"
          + (f", {out}/map.md" if sweep.map is not None else ""))
    return EXIT_COMPLETED
