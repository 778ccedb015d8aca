"""The removal map's update, timed alone: its cost per sample, and its map for a before/after check.

    python3 scripts/removal_update_bench.py [--scenario raster_flat] [--duration 25]
        [--from 5] [--tool-motion rotary --rpm 3000] [--save map.npz] [--compare ref.npz]

Runs the scenario with its removal map (ProcessConfig's defaults if it has none) from 0 to
`duration` simulated seconds in this process and times every update of the map (a sample
every ProcessConfig.sample_period): the whole callback, and inside it each input read (the
plant's contact results, the poses, the velocities: the Drake work a read triggers). It
prints, over the samples from `--from` on that found a contact patch, the medians (µs per
sample) of the whole update, of the map's own Python (the update less its reads) and of
each read, and the window's wall time per plant step. `--no-removal` runs the same window
without the map (its wall time only). `--save` writes the map (volumes, totals) at the
end; `--compare` checks it against a saved one, cell by cell, at 1e-9 relative (of the
map's largest cell), and exits 1 if it differs. `--replay N` instead keeps the diagram's
context every second from `--from` on and runs the map's update on each N times over
(its reads then cached): the median over the contexts of each one's fastest, in CPU time
(the least disturbed by other work on the machine). With DRAKE_POLISH_REMOVAL_KERNEL=numpy in
the environment it times the numpy update instead of the compiled one (core.preston_kernel).
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the worktree's package first

from pydrake.common import RandomGenerator  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import InputPort  # noqa: E402

from drake_polish.diagram import MakePolishingDiagram  # noqa: E402
from drake_polish.model_paths import scenarios_dir  # noqa: E402
from drake_polish.scenario import load_polishing_scenario  # noqa: E402
from drake_polish.systems.removal import ProcessConfig, ToolMotionConfig  # noqa: E402

RTOL = 1e-9


class UpdateProbe:
    """Attached as the removal system's profiler: times each callback and its input reads."""

    def __init__(self):
        self.samples = []  # (t, whole s, {port name: s})
        self._reads = None

    def run(self, callback, args):
        self._reads = {}
        start = time.perf_counter()
        try:
            return callback(*args)
        finally:
            whole = time.perf_counter() - start
            self.samples.append((args[0].get_time(), whole, self._reads))
            self._reads = None

    def hook(self, original_eval):
        def timed_eval(port, context):
            if self._reads is None:
                return original_eval(port, context)
            start = time.perf_counter()
            try:
                return original_eval(port, context)
            finally:
                name = port.get_name()
                self._reads[name] = self._reads.get(name, 0.0) + time.perf_counter() - start
        return timed_eval


def load(args):
    path = Path(args.scenario)
    if not path.exists():
        path = scenarios_dir() / f"{args.scenario}.yaml"
    scenario = load_polishing_scenario(path)
    if args.no_removal:
        scenario.process = None
        return scenario
    if scenario.process is None:
        scenario.process = ProcessConfig()
    if args.tool_motion:
        scenario.process.tool_motion = ToolMotionConfig(kind=args.tool_motion, rpm=args.rpm)
    return scenario


def _started(scenario):
    """(the diagram, its initialised simulator, the simulator's context), seeded."""
    built = MakePolishingDiagram(scenario)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.seed))
    simulator.Initialize()
    return built, simulator, context


def simulate(scenario, args):
    """(the diagram, its context, the probe, wall s of the window from `--from`)."""
    built, simulator, context = _started(scenario)
    probe = UpdateProbe()
    if built.removal is not None:
        built.removal._profiler = probe
    original_eval = InputPort.Eval
    InputPort.Eval = probe.hook(original_eval)
    try:
        simulator.AdvanceTo(args.start)
        wall0 = time.perf_counter()
        simulator.AdvanceTo(args.duration)
        wall = time.perf_counter() - wall0
    finally:
        InputPort.Eval = original_eval
        if built.removal is not None:
            built.removal._profiler = None
    return built, context, probe, wall


def report(probe, args, wall, h):
    steps = (args.duration - args.start) / h
    print(f"window {args.start:g}-{args.duration:g} s: {1e6 * wall / steps:.0f} µs wall per "
          f"plant step ({wall:.2f} s)")
    rows = [(whole, reads) for t, whole, reads in probe.samples
            if t >= args.start and "body_poses" in reads]  # poses are read only in contact
    if not rows:
        return
    whole = np.array([w for w, _ in rows]) * 1e6
    own = np.array([w - sum(r.values()) for w, r in rows]) * 1e6
    print(f"samples in contact: {len(rows)} of {len(probe.samples)}")
    print(f"  update, whole: median {np.median(whole):.0f} µs per sample")
    print(f"  the map's own (update less its reads): median {np.median(own):.0f} µs")
    for name in sorted({name for _, reads in rows for name in reads}):
        values = np.array([r.get(name, 0.0) for _, r in rows]) * 1e6
        print(f"  read {name}: median {np.median(values):.0f} µs")


def replay(scenario, args):
    """The map's update on contexts kept along the run, each timed `args.replay` times."""
    built, simulator, context = _started(scenario)
    removal, best, first = built.removal, [], []
    for t in np.arange(args.start, args.duration, 1.0):
        simulator.AdvanceTo(t)
        root = context.Clone()  # kept: the subcontext is a part of it
        sub = removal.GetMyContextFromRoot(root)
        state = removal.AllocateDiscreteVariables()
        start = time.process_time()
        removal._update(sub, state)  # the reads computed (the plant's contact solve) and cached
        first.append(time.process_time() - start)
        times = []
        for _ in range(args.replay):
            start = time.process_time()
            removal._update(sub, state)
            times.append(time.process_time() - start)
        best.append(min(times))
    print(f"replay: the map's update on {len(best)} contexts ({args.start:g}-{args.duration:g} s), "
          f"each its fastest of {args.replay}: median {1e6 * np.median(best):.0f} µs, "
          f"range {1e6 * min(best):.0f}-{1e6 * max(best):.0f} µs; the first on each, its reads "
          f"computed there and not by the plant's step: median {1e6 * np.median(first):.0f} µs")


def compare(built, context, reference: Path) -> bool:
    volumes, totals = current_map(built, context)
    saved = np.load(reference)
    scale = max(float(np.abs(saved["volumes"]).max()), 1e-300)
    cells = float(np.abs(volumes - saved["volumes"]).max()) / scale
    sums = np.abs(totals - saved["totals"]) / np.maximum(np.abs(saved["totals"]), 1e-300)
    ok = cells <= RTOL and bool(np.all(sums <= RTOL))
    print(f"against {reference}: largest cell difference {cells:.2e} of the largest cell, "
          f"totals {', '.join(f'{s:.2e}' for s in sums)} relative: "
          f"{'equal' if ok else 'DIFFERENT'} at {RTOL:g}")
    return ok


def current_map(built, context):
    sub = built.removal.GetMyContextFromRoot(context)
    totals = built.removal.totals(sub)
    return built.removal.volumes(sub), np.array(list(totals.values()))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="raster_flat", help="a shipped name or a file")
    parser.add_argument("--duration", type=float, default=25.0)
    parser.add_argument("--from", dest="start", type=float, default=5.0)
    parser.add_argument("--tool-motion", choices=("rotary", "orbital"))
    parser.add_argument("--rpm", type=float, default=3000.0)
    parser.add_argument("--no-removal", action="store_true")
    parser.add_argument("--replay", type=int, metavar="N")
    parser.add_argument("--save", type=Path)
    parser.add_argument("--compare", type=Path)
    args = parser.parse_args()
    scenario = load(args)
    if args.replay:
        replay(scenario, args)
        return 0
    built, context, probe, wall = simulate(scenario, args)
    report(probe, args, wall, scenario.station.plant.time_step)
    if built.removal is None:
        return 0
    if args.save:
        volumes, totals = current_map(built, context)
        np.savez(args.save, volumes=volumes, totals=totals)
    if args.compare and not compare(built, context, args.compare):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
